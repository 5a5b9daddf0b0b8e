#include "femdem/dem/preparation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "femdem/dem/error.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/rev.hpp"
#include "neighbour_list.hpp"
#include "random.hpp"

namespace femdem::dem {

ContactMaterial contact_material(const RevConfig& config) {
  ContactMaterial m;
  m.normal_stiffness = config.kappa;  // kn = kappa sigma2 with sigma2 = 1
  m.tangential_stiffness = config.kappa * config.kt_over_kn;
  m.friction = config.mu;
  m.cohesion_force = config.p_star;  // f_c = p* a sigma2 with a = sigma2 = 1
  m.damping_ratio = config.damping_ratio;
  return m;
}

namespace {

double max_diameter(const RevConfig& config) {
  return 2.0 / (1.0 + config.d_min_over_d_max);
}

// Both the normal mode (2 kn / m) and the tangential one (translation plus rotation of two
// disks: 6 kt / m) of the lightest pair limit the explicit step.
double critical_stiffness(const RevConfig& config) {
  return std::max(config.kappa, 3.0 * config.kappa * config.kt_over_kn);
}

bool equilibrated(const Rev& rev, const PreparationConfig& prep, double* stress_error) {
  const Eigen::Matrix2d error = rev.contact_stress() + Eigen::Matrix2d::Identity();
  *stress_error = error.cwiseAbs().maxCoeff();
  if (*stress_error > prep.stress_tolerance) return false;
  if (rev.unbalanced_force_ratio() > prep.unbalanced_force_tolerance) return false;
  return rev.kinetic_energy() <= prep.kinetic_tolerance * rev.elastic_energy();
}

std::uint64_t run_until_equilibrated(Rev& rev, const CellControl& control,
                                     const PreparationConfig& prep, const char* phase,
                                     double* stress_error) {
  const std::uint64_t chunk = 200;
  std::uint64_t steps = 0;
  while (!equilibrated(rev, prep, stress_error)) {
    if (steps >= prep.max_steps) {
      std::ostringstream msg;
      msg << "sample preparation: " << phase << " did not reach equilibrium in " << steps
          << " steps (stress error " << *stress_error << ", unbalanced force ratio "
          << rev.unbalanced_force_ratio() << "); raise preparation.max_steps or the tolerances";
      throw DemError(msg.str());
    }
    rev.advance(control, chunk);
    steps += chunk;
  }
  return steps;
}

}  // namespace

double stable_time_step(const RevConfig& config) {
  const double d_min = config.d_min_over_d_max * max_diameter(config);
  const double m_min = grain_mass(0.5 * d_min);
  return config.dt_fraction * std::sqrt(m_min / critical_stiffness(config));
}

RevState prepare_rev(const RevConfig& config, PreparationReport* report) {
  validate(config, "REV configuration");
  const auto start = std::chrono::steady_clock::now();
  detail::UniformRandom random(config.seed);
  const std::size_t n = static_cast<std::size_t>(config.n_grains);
  const double d_max = max_diameter(config);
  const double d_min = config.d_min_over_d_max * d_max;

  // 1. Diameters uniform in [d_min, d_max] (mean 1), inserted largest first.
  std::vector<double> radius(n);
  for (double& r : radius) r = 0.5 * (d_min + (d_max - d_min) * random());
  std::sort(radius.begin(), radius.end(), std::greater<>());
  double solid = 0.0;
  for (double r : radius) solid += grain_mass(r);
  const double side = std::sqrt(solid / config.preparation.initial_packing_fraction);

  RevState state;
  state.h = side * Eigen::Matrix2d::Identity();
  state.skin = config.skin;
  state.time_step = stable_time_step(config);
  ContactMaterial frictionless = contact_material(config);
  frictionless.friction = 0.0;
  frictionless.cohesion_force = 0.0;
  state.material = frictionless;
  detail::check_cell_size(state.h * std::sqrt(config.preparation.initial_packing_fraction / 0.9),
                          0.5 * d_max, config.skin);

  // 2. Random sequential insertion without overlap (minimum image).
  for (std::size_t i = 0; i < n; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double s0 = random(), s1 = random();
      placed = true;
      for (std::size_t j = 0; j < i && placed; ++j) {
        double d0 = s0 - state.sx[j], d1 = s1 - state.sy[j];
        d0 -= std::nearbyint(d0);
        d1 -= std::nearbyint(d1);
        const double reach = radius[i] + state.radius[j];
        if (side * side * (d0 * d0 + d1 * d1) < reach * reach) placed = false;
      }
      if (placed) {
        state.radius.push_back(radius[i]);
        state.sx.push_back(s0);
        state.sy.push_back(s1);
      }
    }
    if (!placed)
      throw DemError("sample preparation: could not insert grain " + std::to_string(i) +
                     " without overlap; lower preparation.initial_packing_fraction");
  }
  state.vx.assign(n, 0.0);
  state.vy.assign(n, 0.0);
  state.omega.assign(n, 0.0);

  // 3. Isotropic compaction to sigma2 = 1, frictionless and cohesionless.
  Rev rev(state);
  const PreparationConfig& prep = config.preparation;
  double stress_error = 0.0;
  CellControl compaction = CellControl::isotropic_stress(1.0, prep.inertial_number);
  compaction.servo_periods = prep.servo_periods;
  const std::uint64_t compaction_steps =
      run_until_equilibrated(rev, compaction, prep, "frictionless compaction", &stress_error);

  // 4. Switch on friction and cement: every contact present now is cemented.
  RevState compacted = rev.state();
  std::uint64_t bonds = 0;
  for (auto& flag : compacted.pair_flags) {
    if (flag & kTouching) {
      flag |= kCemented;
      ++bonds;
    }
  }
  compacted.material = contact_material(config);
  compacted.broken_by_opening = compacted.broken_by_sliding = 0;
  compacted.controller = ControllerMemory{};
  rev.set_state(compacted);

  // 5. Re-equilibrate at sigma2 under stress control with both on.
  CellControl hold = CellControl::isotropic_stress(1.0, 0.1 * prep.inertial_number);
  hold.servo_periods = prep.servo_periods;
  const std::uint64_t equilibration_steps = run_until_equilibrated(
      rev, hold, prep, "equilibration with friction and cement", &stress_error);

  // 6. The reference state.
  RevState reference = rev.state();
  reference.h_reference = reference.h;
  reference.remap = Eigen::Matrix2i::Identity();
  reference.velocity_gradient.setZero();
  reference.controller = ControllerMemory{};
  reference.time = 0.0;
  reference.steps = 0;
  std::uint64_t intact = 0;
  for (auto flag : reference.pair_flags) intact += (flag & kCemented) ? 1 : 0;
  const std::uint64_t broken = reference.broken_by_opening + reference.broken_by_sliding;
  reference.cemented_at_reference = intact;
  reference.broken_by_opening = reference.broken_by_sliding = 0;
  rev.set_state(reference);
  rev.reset_energy_ledger();
  reference = rev.state();

  if (report) {
    const RevMeasures m = measure(rev);
    report->compaction_steps = compaction_steps;
    report->equilibration_steps = equilibration_steps;
    report->bonds_at_switch_on = bonds;
    report->bonds_broken_in_equilibration = broken;
    report->bonds_at_reference = intact;
    report->packing_fraction = m.packing_fraction;
    report->coordination = m.coordination;
    report->coordination_without_rattlers = m.coordination_without_rattlers;
    report->pressure = m.pressure;
    report->stress_error = stress_error;
    report->wall_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return reference;
}

}  // namespace femdem::dem
