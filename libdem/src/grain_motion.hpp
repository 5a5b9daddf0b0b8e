#pragma once
// The per-grain loops of a leapfrog step (internal), as free functions over raw arrays so that
// the compiler sees they do not alias and vectorizes them. Every operation is per grain (and a
// maximum, which is exact in any order), so any vector width gives the same bits.
#include <cstddef>

namespace femdem::dem::detail {

// v += dt f / m and omega += dt torque / I, with the per-grain inverses.
void kick(std::size_t n, double dt, const double* fx, const double* fy, const double* torque,
          const double* inverse_mass, const double* inverse_inertia, double* vx, double* vy,
          double* omega);

// s += m v with m = dt h_mid^-1 (row-major m00, m01, m10, m11), wrapped into [0, 1); returns
// the largest squared speed |v|^2.
double drift(std::size_t n, double m00, double m01, double m10, double m11, const double* vx,
             const double* vy, double* sx, double* sy);

}  // namespace femdem::dem::detail
