// The reference contact loop: one pair at a time, in list order (see contact_loop.hpp).
#include <algorithm>
#include <cmath>

#include "contact_loop.hpp"

namespace femdem::dem::detail {

template <bool kTrackEnergy>
void contact_loop_scalar(const ContactLoopInput& in, double* __restrict fx, double* __restrict fy,
                         double* __restrict tq, ContactLoopSums& sums) {
  const double* __restrict r = in.radius;
  const double* __restrict sx = in.sx;
  const double* __restrict sy = in.sy;
  const double* __restrict vx = in.vx;
  const double* __restrict vy = in.vy;
  const double* __restrict om = in.omega;
  const std::uint32_t* __restrict first = in.first;
  const std::uint32_t* __restrict second = in.second;
  const double* __restrict damping = in.damping;
  double* __restrict tangential = in.tangential;
  std::uint8_t* __restrict flags = in.flags;
  const double h00 = in.h00, h01 = in.h01, h10 = in.h10, h11 = in.h11;
  const double l00 = in.l00, l01 = in.l01, l10 = in.l10, l11 = in.l11;
  const double dt = in.dt;
  const ContactConstants& constants = in.constants;

  ContactLoopSums acc;
  double slip_partial[8] = {}, bond_partial[8] = {},
         dashpot_partial[8] =
             {};  // the ledger's  // a local copy: the compiler keeps its members in registers
  for (std::size_t k = 0; k < in.pairs; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const double dsx = minimum_image(sx[j] - sx[i]);
    const double dsy = minimum_image(sy[j] - sy[i]);
    const double lx = h00 * dsx + h01 * dsy;
    const double ly = h10 * dsx + h11 * dsy;
    const double d2 = lx * lx + ly * ly;
    const double rsum = r[i] + r[j];
    if (d2 >= rsum * rsum) {
      // Open: the history is forgotten and a cement bond, if any, is lost for good.
      if (flags[k]) {
        acc.broken_opening += (flags[k] & kCemented) ? 1 : 0;
        flags[k] = 0;
        tangential[k] = 0.0;
      }
      continue;
    }
    const double dist = std::sqrt(d2);
    acc.overlap_excess =
        std::max(acc.overlap_excess, (rsum - dist) - in.max_overlap_fraction * rsum);
    const double inv_dist = 1.0 / dist;
    const double nx = lx * inv_dist, ny = ly * inv_dist;
    // Velocity of the contact point of j relative to that of i (affine part L l included).
    const double rvx = vx[j] - vx[i] + l00 * lx + l01 * ly;
    const double rvy = vy[j] - vy[i] + l10 * lx + l11 * ly;
    const double normal_velocity = rvx * nx + rvy * ny;
    const double tangential_velocity = -rvx * ny + rvy * nx - (om[i] * r[i] + om[j] * r[j]);
    const ContactStep c = contact_step(constants, rsum - dist, normal_velocity, tangential_velocity,
                                       damping[k], tangential[k], flags[k]);
    acc.broken_sliding += (flags[k] & kCemented) && !(c.flags & kCemented) ? 1 : 0;
    tangential[k] = c.tangential_force;
    flags[k] = c.flags;
    const double fxk = c.normal_force * nx - c.tangential_force * ny;
    const double fyk = c.normal_force * ny + c.tangential_force * nx;
    fx[j] += fxk;
    fy[j] += fyk;
    fx[i] -= fxk;
    fy[i] -= fyk;
    tq[i] -= r[i] * c.tangential_force;
    tq[j] -= r[j] * c.tangential_force;
    acc.s00 += fxk * lx;
    acc.s01 += fxk * ly;
    acc.s10 += fyk * lx;
    acc.s11 += fyk * ly;
    acc.branch_sum += d2;
    acc.damping_branch_sum += damping[k] * d2;
    if constexpr (kTrackEnergy) {
      const std::size_t lane = k % 8;
      slip_partial[lane] += c.friction_loss;
      bond_partial[lane] += c.breakage_energy;
      dashpot_partial[lane] += damping[k] * normal_velocity * normal_velocity * dt;
    }
    ++acc.touching;
  }
  if constexpr (kTrackEnergy) {
    acc.friction_loss = lane_sum(slip_partial);
    acc.breakage = lane_sum(bond_partial);
    acc.damping_loss = lane_sum(dashpot_partial);
  }
  sums = acc;
}

template void contact_loop_scalar<true>(const ContactLoopInput&, double*, double*, double*,
                                        ContactLoopSums&);
template void contact_loop_scalar<false>(const ContactLoopInput&, double*, double*, double*,
                                         ContactLoopSums&);

}  // namespace femdem::dem::detail
