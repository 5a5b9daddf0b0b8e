#pragma once
// The touching contacts of an REV with their geometry and forces, as both tangents of the
// contact network (elastic_tangent.cpp, condensed_tangent.cpp) need them.
#include <cstdint>

#include "femdem/dem/rev.hpp"

namespace femdem::couple::detail {

/// Index of the component (i, j) of a 2x2 tensor in a Mat4 row or column.
inline int tensor_index(int i, int j) {
  return 2 * i + j;
}

/// A contact (forces on grain b = second from a = first): l = x_b - x_a, n = l/|l|, t = e3 x n,
/// fn = kn overlap - fc (cemented), ft the tangential spring, f = fn n + ft t.
struct TouchingContact {
  std::uint32_t a, b;
  Eigen::Vector2d l, n, t, f;
  double dist, fn, ft;
  bool sliding;
};

/// Calls visit(TouchingContact) for every pair of the contact list whose grains overlap.
template <class Visit>
void for_each_touching_contact(const dem::Rev& rev, Visit&& visit) {
  const dem::RevState& s = rev.state();
  const dem::ContactMaterial& m = s.material;
  for (std::size_t k = 0; k < s.pair_first.size(); ++k) {
    TouchingContact c;
    c.a = s.pair_first[k];
    c.b = s.pair_second[k];
    c.l = rev.branch(c.a, c.b);
    c.dist = c.l.norm();
    const double overlap = s.radius[c.a] + s.radius[c.b] - c.dist;
    if (!(overlap > 0.0)) continue;
    c.n = c.l / c.dist;
    c.t = Eigen::Vector2d(-c.n.y(), c.n.x());
    const std::uint8_t flags = s.pair_flags[k];
    c.fn = m.normal_stiffness * overlap - ((flags & dem::kCemented) ? m.cohesion_force : 0.0);
    c.ft = s.tangential_force[k];
    c.f = c.fn * c.n + c.ft * c.t;
    c.sliding = (flags & dem::kSliding) != 0;
    visit(c);
  }
}

}  // namespace femdem::couple::detail
