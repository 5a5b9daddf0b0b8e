#include "femdem/fem/loads.hpp"

namespace femdem::fem {

void follower_pressure_force(LineType type, const std::vector<Vec2>& x, double p,
                             Eigen::VectorXd& f, Eigen::MatrixXd* dfdx) {
  const int n = node_count(type);
  f.setZero(2 * n);
  if (dfdx) dfdx->setZero(2 * n, 2 * n);
  Eigen::VectorXd N, dN;
  // n ds = (t_y, -t_x) ds with t = dx/ds: the integrand is at most cubic for L3.
  for (const auto& [s, w] : gauss_legendre(3)) {
    line_shape_functions(type, s, N, dN);
    Vec2 t = Vec2::Zero();
    for (int a = 0; a < n; ++a) t += dN(a) * x[a];
    for (int a = 0; a < n; ++a) {
      f(2 * a) += -p * w * N(a) * t(1);
      f(2 * a + 1) += p * w * N(a) * t(0);
      if (dfdx)
        for (int b = 0; b < n; ++b) {
          (*dfdx)(2 * a, 2 * b + 1) += -p * w * N(a) * dN(b);
          (*dfdx)(2 * a + 1, 2 * b) += p * w * N(a) * dN(b);
        }
    }
  }
}

}  // namespace femdem::fem
