#pragma once
// The contact loop of a time step (internal): forces, torques and the Love-Weber sums of every
// neighbour pair, in two implementations that give the same bits.
//
// * `contact_loop_scalar`: plain structure-of-arrays code over the sorted half list, the
//   reference and the fallback on any CPU;
// * `contact_loop_avx512`: eight pairs at a time (AVX-512F, selected at run time). The pair's
//   arithmetic is the scalar one operation for operation (no FMA contraction in that file, IEEE
//   sqrt and division), and everything order-dependent (the force scatter, the sums) is done in
//   pair order by a scalar pass over each block's touching contacts. So the two paths agree to
//   the last bit (tested on every REV of the test suite), and a result never depends on the CPU
//   it was computed on.
#include <cstddef>
#include <cstdint>

#include "contact_law.hpp"

namespace femdem::dem::detail {

struct ContactLoopInput {
  const double* sx;
  const double* sy;
  const double* vx;
  const double* vy;
  const double* omega;
  const double* radius;
  const double* damping;  // per pair
  const std::uint32_t* first;
  const std::uint32_t* second;
  double* tangential;   // per pair, updated
  std::uint8_t* flags;  // per pair, updated
  std::size_t grains;
  std::size_t pairs;
  double h00, h01, h10, h11;  // cell matrix
  double l00, l01, l10, l11;  // velocity gradient
  double dt;
  ContactConstants constants;
  double max_overlap_fraction;
};

// Forces accumulate into fx, fy, tq (zeroed by the caller); the stress sums are in pair order.
// The energy ledger's three sums are in eight partial sums, partial l over the pairs k with
// k mod 8 = l in order, added as `lane_sum` does: they feed no force, and the vector kernel
// then keeps them in its lanes instead of scattering them (the result is the same in both).
struct ContactLoopSums {
  double s00 = 0, s01 = 0, s10 = 0, s11 = 0;  // sum of f (x) l over touching contacts
  double branch_sum = 0, damping_branch_sum = 0;
  double friction_loss = 0, damping_loss = 0, breakage = 0;  // only with the energy ledger
  std::uint64_t broken_sliding = 0, broken_opening = 0;
  std::size_t touching = 0;
  double overlap_excess = -1.0;  // max over contacts of overlap - max_overlap_fraction * rsum
};

// ((p0 + p1) + (p2 + p3)) + ((p4 + p5) + (p6 + p7)): the fixed order of the ledger's partials.
inline double lane_sum(const double* partial) {
  return ((partial[0] + partial[1]) + (partial[2] + partial[3])) +
         ((partial[4] + partial[5]) + (partial[6] + partial[7]));
}

template <bool kTrackEnergy>
void contact_loop_scalar(const ContactLoopInput& in, double* fx, double* fy, double* tq,
                         ContactLoopSums& sums);

// True when this CPU runs AVX-512F and the library was built with the kernel (x86-64 GCC/Clang).
bool avx512_contact_loop_available();
template <bool kTrackEnergy>
void contact_loop_avx512(const ContactLoopInput& in, double* fx, double* fy, double* tq,
                         ContactLoopSums& sums);

}  // namespace femdem::dem::detail
