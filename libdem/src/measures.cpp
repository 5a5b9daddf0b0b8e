#include "femdem/dem/measures.hpp"

#include <cmath>

namespace femdem::dem {

RevMeasures measure(const Rev& rev, int orientation_bins) {
  const RevState& s = rev.state();
  const std::size_t n = s.size();
  RevMeasures m;
  m.stress = rev.contact_stress();
  m.deformation_gradient = deformation_gradient(s);
  const double area = rev.cell_area();

  double solid = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double mass = grain_mass(s.radius[i]);
    solid += mass;  // density 1: mass = area
    const Eigen::Vector2d v(s.vx[i], s.vy[i]);
    m.kinetic_stress -= mass * v * v.transpose() / area;
  }
  m.packing_fraction = solid / area;

  m.orientation_histogram.assign(std::max(1, orientation_bins), 0);
  std::vector<int> degree(n, 0);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> touching;
  for (std::size_t k = 0; k < s.pair_first.size(); ++k) {
    if (!(s.pair_flags[k] & kTouching)) continue;
    const std::uint32_t i = s.pair_first[k], j = s.pair_second[k];
    touching.emplace_back(i, j);
    ++degree[i];
    ++degree[j];
    if (s.pair_flags[k] & kCemented) ++m.cemented;
    if (s.pair_flags[k] & kSliding) ++m.sliding;
    const Eigen::Vector2d normal = rev.branch(i, j).normalized();
    m.fabric += normal * normal.transpose();
    double angle = std::atan2(normal.y(), normal.x());
    if (angle < 0.0) angle += M_PI;
    const int bin =
        std::min(orientation_bins - 1, static_cast<int>(angle / M_PI * orientation_bins));
    ++m.orientation_histogram[std::max(0, bin)];
  }
  m.contacts = touching.size();
  if (m.contacts) m.fabric /= static_cast<double>(m.contacts);
  m.coordination = n ? 2.0 * m.contacts / n : 0.0;

  // Rattlers: peel grains with fewer than two contacts until none is left.
  std::vector<bool> rattler(n, false);
  bool changed = true;
  std::vector<int> live = degree;
  while (changed) {
    changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (rattler[i] || live[i] >= 2) continue;
      rattler[i] = true;
      changed = true;
      for (const auto& [a, b] : touching) {
        if (a == i && !rattler[b]) --live[b];
        if (b == i && !rattler[a]) --live[a];
      }
    }
  }
  std::size_t kept_contacts = 0;
  for (const auto& [a, b] : touching)
    if (!rattler[a] && !rattler[b]) ++kept_contacts;
  for (std::size_t i = 0; i < n; ++i) m.rattlers += rattler[i];
  const std::size_t kept = n - m.rattlers;
  m.coordination_without_rattlers = kept ? 2.0 * kept_contacts / kept : 0.0;

  m.pressure = -0.5 * m.stress.trace();
  m.cemented_fraction =
      s.cemented_at_reference ? static_cast<double>(m.cemented) / s.cemented_at_reference : 0.0;
  m.sliding_fraction = m.contacts ? static_cast<double>(m.sliding) / m.contacts : 0.0;
  m.kinetic_energy = rev.kinetic_energy();
  m.potential_energy = rev.potential_energy();
  const double elastic = rev.elastic_energy();
  m.kinetic_ratio = elastic > 0.0 ? m.kinetic_energy / elastic : 0.0;
  m.unbalanced_force_ratio = rev.unbalanced_force_ratio();
  m.energy_balance_error = rev.energy_balance_error();
  const Eigen::Matrix2d d = 0.5 * (s.velocity_gradient + s.velocity_gradient.transpose());
  const double rate =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(d).eigenvalues().cwiseAbs().maxCoeff();
  // Grain density is 1 and the mean diameter a = 1 in REV units.
  m.inertial_number = m.pressure > 0.0 ? rate * std::sqrt(1.0 / m.pressure) : 0.0;
  return m;
}

}  // namespace femdem::dem
