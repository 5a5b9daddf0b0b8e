// Kick and drift (grain_motion.hpp). Compiled for the baseline x86-64 and, where the CPU has it,
// for AVX-512 (GCC target clones, chosen when the library loads): 8 lanes instead of 2. This
// file is compiled with -ffp-contract=off so that the AVX-512 clone does not fuse the
// multiply-adds: both clones then round alike and the choice never changes a result.
#include "grain_motion.hpp"

#include <algorithm>

#include "contact_law.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define FEMDEM_GRAIN_LOOP __attribute__((target_clones("avx512f", "default")))
#else
#define FEMDEM_GRAIN_LOOP
#endif

namespace femdem::dem::detail {

FEMDEM_GRAIN_LOOP void kick(std::size_t n, double dt, const double* __restrict fx,
                            const double* __restrict fy, const double* __restrict torque,
                            const double* __restrict inverse_mass,
                            const double* __restrict inverse_inertia, double* __restrict vx,
                            double* __restrict vy, double* __restrict omega) {
  for (std::size_t i = 0; i < n; ++i) {
    vx[i] += dt * fx[i] * inverse_mass[i];
    vy[i] += dt * fy[i] * inverse_mass[i];
    omega[i] += dt * torque[i] * inverse_inertia[i];
  }
}

FEMDEM_GRAIN_LOOP double drift(std::size_t n, double m00, double m01, double m10, double m11,
                               const double* __restrict vx, const double* __restrict vy,
                               double* __restrict sx, double* __restrict sy) {
  for (std::size_t i = 0; i < n; ++i) {
    sx[i] = wrap_unit(sx[i] + m00 * vx[i] + m01 * vy[i]);
    sy[i] = wrap_unit(sy[i] + m10 * vx[i] + m11 * vy[i]);
  }
  // Four partial maxima: the reduction then pipelines (max is exact, so the order is free).
  double partial[4] = {0.0, 0.0, 0.0, 0.0};
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4)
    for (int lane = 0; lane < 4; ++lane) {
      const double v2 = vx[i + lane] * vx[i + lane] + vy[i + lane] * vy[i + lane];
      partial[lane] = v2 > partial[lane] ? v2 : partial[lane];
    }
  for (; i < n; ++i) partial[0] = std::max(partial[0], vx[i] * vx[i] + vy[i] * vy[i]);
  return std::max(std::max(partial[0], partial[1]), std::max(partial[2], partial[3]));
}

}  // namespace femdem::dem::detail
