#include "neighbour_list.hpp"

#include <algorithm>
#include <limits>
#include <cmath>
#include <numeric>
#include <sstream>

#include "contact_law.hpp"
#include "femdem/dem/error.hpp"

namespace femdem::dem::detail {

Eigen::Vector2d perpendicular_widths(const Eigen::Matrix2d& h) {
  const double area = std::abs(h.determinant());
  // Width across the faces spanned by column 1 is measured along reduced coordinate 0.
  return {area / h.col(1).norm(), area / h.col(0).norm()};
}

void check_cell_size(const Eigen::Matrix2d& h, double max_radius, double skin) {
  const double cutoff = 2.0 * max_radius + skin;
  const Eigen::Vector2d widths = perpendicular_widths(h);
  if (widths.minCoeff() <= 2.0 * cutoff) {
    std::ostringstream msg;
    msg << "REV cell too small: its perpendicular widths are " << widths(0) << " and " << widths(1)
        << " grain diameters, but the minimum-image convention needs more than " << 2.0 * cutoff
        << " (twice the largest diameter plus the skin); use more grains";
    throw DemError(msg.str());
  }
}

namespace {

inline std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace

void build_neighbour_list(RevState& state, double max_radius) {
  check_cell_size(state.h, max_radius, state.skin);
  const std::size_t n = state.size();
  const double cutoff_max = 2.0 * max_radius + state.skin;
  const Eigen::Vector2d widths = perpendicular_widths(state.h);
  const int bins_x = static_cast<int>(std::floor(widths(0) / cutoff_max));
  const int bins_y = static_cast<int>(std::floor(widths(1) / cutoff_max));
  const Eigen::Matrix2d& h = state.h;

  std::vector<std::uint64_t> keys;
  keys.reserve(3 * n);
  auto consider = [&](std::uint32_t i, std::uint32_t j) {
    const double dsx = minimum_image(state.sx[j] - state.sx[i]);
    const double dsy = minimum_image(state.sy[j] - state.sy[i]);
    const double lx = h(0, 0) * dsx + h(0, 1) * dsy;
    const double ly = h(1, 0) * dsx + h(1, 1) * dsy;
    const double reach = state.radius[i] + state.radius[j] + state.skin;
    if (lx * lx + ly * ly < reach * reach) keys.push_back(i < j ? pair_key(i, j) : pair_key(j, i));
  };

  if (bins_x < 3 || bins_y < 3) {
    for (std::uint32_t i = 0; i < n; ++i)
      for (std::uint32_t j = i + 1; j < n; ++j) consider(i, j);
  } else {
    // Counting sort of the grains into bins.
    const std::size_t n_bins = static_cast<std::size_t>(bins_x) * bins_y;
    std::vector<std::uint32_t> bin_of(n), bin_start(n_bins + 1, 0), sorted(n);
    for (std::size_t i = 0; i < n; ++i) {
      const int bx = std::min(bins_x - 1, static_cast<int>(state.sx[i] * bins_x));
      const int by = std::min(bins_y - 1, static_cast<int>(state.sy[i] * bins_y));
      bin_of[i] = static_cast<std::uint32_t>(by * bins_x + bx);
      ++bin_start[bin_of[i] + 1];
    }
    std::partial_sum(bin_start.begin(), bin_start.end(), bin_start.begin());
    std::vector<std::uint32_t> fill(bin_start.begin(), bin_start.end() - 1);
    for (std::uint32_t i = 0; i < n; ++i) sorted[fill[bin_of[i]]++] = i;
    for (std::uint32_t i = 0; i < n; ++i) {
      const int bx = static_cast<int>(bin_of[i] % bins_x);
      const int by = static_cast<int>(bin_of[i] / bins_x);
      for (int oy = -1; oy <= 1; ++oy) {
        const int cy = (by + oy + bins_y) % bins_y;
        for (int ox = -1; ox <= 1; ++ox) {
          const int cx = (bx + ox + bins_x) % bins_x;
          const std::size_t cell = static_cast<std::size_t>(cy) * bins_x + cx;
          for (std::uint32_t k = bin_start[cell]; k < bin_start[cell + 1]; ++k) {
            const std::uint32_t j = sorted[k];
            if (j > i) consider(i, j);
          }
        }
      }
    }
  }
  std::sort(keys.begin(), keys.end());

  // Merge the history of pairs that stay in the list.
  std::vector<std::uint32_t> first(keys.size()), second(keys.size());
  std::vector<double> tangential(keys.size(), 0.0);
  std::vector<std::uint8_t> flags(keys.size(), 0);
  std::size_t old = 0;
  const std::size_t old_count = state.pair_first.size();
  for (std::size_t k = 0; k < keys.size(); ++k) {
    first[k] = static_cast<std::uint32_t>(keys[k] >> 32);
    second[k] = static_cast<std::uint32_t>(keys[k] & 0xffffffffu);
    while (old < old_count && pair_key(state.pair_first[old], state.pair_second[old]) < keys[k])
      ++old;
    if (old < old_count && pair_key(state.pair_first[old], state.pair_second[old]) == keys[k]) {
      tangential[k] = state.tangential_force[old];
      flags[k] = state.pair_flags[old];
    }
  }
  // A touching pair is always within the cutoff, so no history is ever dropped here.
  state.pair_first.swap(first);
  state.pair_second.swap(second);
  state.tangential_force.swap(tangential);
  state.pair_flags.swap(flags);
  state.build_sx = state.sx;
  state.build_sy = state.sy;
  state.build_h = state.h;
  ++state.list_builds;
}

double max_displacement_since_build(const RevState& state) {
  if (state.build_sx.size() != state.size()) return std::numeric_limits<double>::infinity();
  const Eigen::Matrix2d& h = state.h;
  double max_move2 = 0.0;
  for (std::size_t i = 0; i < state.size(); ++i) {
    const double dsx = minimum_image(state.sx[i] - state.build_sx[i]);
    const double dsy = minimum_image(state.sy[i] - state.build_sy[i]);
    const double dx = h(0, 0) * dsx + h(0, 1) * dsy;
    const double dy = h(1, 0) * dsx + h(1, 1) * dsy;
    max_move2 = std::max(max_move2, dx * dx + dy * dy);
  }
  return std::sqrt(max_move2);
}

bool neighbour_list_stale(const RevState& state, double max_radius) {
  if (state.build_sx.size() != state.size()) return true;
  // Affine change of every branch vector since the build: |(h h_b^-1 - I) l| <= ||.||_F |l|.
  const double strain = (state.h * state.build_h.inverse() - Eigen::Matrix2d::Identity()).norm();
  const double cutoff_max = 2.0 * max_radius + state.skin;
  return 2.0 * max_displacement_since_build(state) + strain * cutoff_max >= state.skin;
}

bool reduce_lattice(RevState& state) {
  Eigen::Matrix2d h = state.h;
  Eigen::Matrix2i step = Eigen::Matrix2i::Identity();
  bool changed = false;
  for (int iteration = 0; iteration < 64; ++iteration) {
    const Eigen::Vector2d a = h.col(0), b = h.col(1);
    const double aa = a.squaredNorm(), bb = b.squaredNorm(), ab = a.dot(b);
    // Reduced when |a.b| <= min(|a|^2, |b|^2) / 2: cell angle between 60 and 120 degrees.
    if (std::abs(ab) <= 0.5 * std::min(aa, bb) * (1.0 + 1e-12)) break;
    Eigen::Matrix2i m = Eigen::Matrix2i::Identity();
    if (aa <= bb) {
      m(0, 1) = -static_cast<int>(std::nearbyint(ab / aa));  // b -= k a
    } else {
      m(1, 0) = -static_cast<int>(std::nearbyint(ab / bb));  // a -= k b
    }
    h = h * m.cast<double>();
    step = step * m;
    changed = true;
  }
  if (!changed) return false;
  // Grains keep their positions: x = h s = h' s' with h' = h step, so s' = step^-1 s.
  const Eigen::Matrix2d inverse = step.cast<double>().inverse();
  for (std::size_t i = 0; i < state.size(); ++i) {
    double s0 = inverse(0, 0) * state.sx[i] + inverse(0, 1) * state.sy[i];
    double s1 = inverse(1, 0) * state.sx[i] + inverse(1, 1) * state.sy[i];
    s0 -= std::floor(s0);
    s1 -= std::floor(s1);
    state.sx[i] = s0 < 1.0 ? s0 : 0.0;
    state.sy[i] = s1 < 1.0 ? s1 : 0.0;
  }
  state.h = h;
  state.remap = state.remap * step;
  ++state.remaps;
  return true;
}

}  // namespace femdem::dem::detail
