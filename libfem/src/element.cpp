#include "femdem/fem/element.hpp"

#include <cmath>

namespace femdem::fem {

int node_count(ElementType type) {
  switch (type) {
    case ElementType::Q4:
      return 4;
    case ElementType::T6:
      return 6;
    case ElementType::Q8:
      return 8;
  }
  return 0;
}

int node_count(LineType type) {
  return type == LineType::L2 ? 2 : 3;
}

std::string to_string(ElementType type) {
  switch (type) {
    case ElementType::Q4:
      return "Q4";
    case ElementType::T6:
      return "T6";
    case ElementType::Q8:
      return "Q8";
  }
  return "?";
}

ElementType element_type_from_string(const std::string& name) {
  if (name == "Q4") return ElementType::Q4;
  if (name == "Q8") return ElementType::Q8;
  if (name == "T6") return ElementType::T6;
  throw Error("unknown element type '" + name + "' (expected Q4, Q8 or T6)");
}

std::vector<std::array<double, 2>> gauss_legendre(int n) {
  switch (n) {
    case 1:
      return {{0.0, 2.0}};
    case 2: {
      const double a = 1.0 / std::sqrt(3.0);
      return {{-a, 1.0}, {a, 1.0}};
    }
    case 3: {
      const double a = std::sqrt(0.6);
      return {{-a, 5.0 / 9.0}, {0.0, 8.0 / 9.0}, {a, 5.0 / 9.0}};
    }
    default:
      throw Error("gauss_legendre: only 1 to 3 points are provided");
  }
}

const std::vector<QuadraturePoint>& quadrature(ElementType type) {
  // Built once: the rules are constants.
  static const std::vector<QuadraturePoint> quad = [] {
    std::vector<QuadraturePoint> q;
    const auto g = gauss_legendre(2);
    // Order: eta outer, xi inner, i.e. (-,-), (+,-), (-,+), (+,+).
    for (const auto& [eta, we] : g)
      for (const auto& [xi, wx] : g) q.push_back({Vec2(xi, eta), wx * we});
    return q;
  }();
  static const std::vector<QuadraturePoint> tri = {{Vec2(1.0 / 6, 1.0 / 6), 1.0 / 6},
                                                   {Vec2(2.0 / 3, 1.0 / 6), 1.0 / 6},
                                                   {Vec2(1.0 / 6, 2.0 / 3), 1.0 / 6}};
  return type == ElementType::T6 ? tri : quad;
}

void shape_functions(ElementType type, const Vec2& p, Eigen::VectorXd& N, Eigen::MatrixXd& dN) {
  const double x = p(0), y = p(1);
  const int n = node_count(type);
  N.resize(n);
  dN.resize(n, 2);
  switch (type) {
    case ElementType::Q4: {
      static const double xs[4] = {-1, 1, 1, -1}, ys[4] = {-1, -1, 1, 1};
      for (int a = 0; a < 4; ++a) {
        N(a) = 0.25 * (1 + xs[a] * x) * (1 + ys[a] * y);
        dN(a, 0) = 0.25 * xs[a] * (1 + ys[a] * y);
        dN(a, 1) = 0.25 * ys[a] * (1 + xs[a] * x);
      }
      break;
    }
    case ElementType::Q8: {
      // gmsh order: corners (-1,-1), (1,-1), (1,1), (-1,1); then mid-sides of edges 01, 12, 23, 30.
      static const double xs[8] = {-1, 1, 1, -1, 0, 1, 0, -1};
      static const double ys[8] = {-1, -1, 1, 1, -1, 0, 1, 0};
      for (int a = 0; a < 4; ++a) {
        const double xa = xs[a], ya = ys[a];
        N(a) = 0.25 * (1 + xa * x) * (1 + ya * y) * (xa * x + ya * y - 1);
        dN(a, 0) = 0.25 * xa * (1 + ya * y) * (2 * xa * x + ya * y);
        dN(a, 1) = 0.25 * ya * (1 + xa * x) * (xa * x + 2 * ya * y);
      }
      for (int a = 4; a < 8; ++a) {
        const double xa = xs[a], ya = ys[a];
        if (xa == 0) {
          N(a) = 0.5 * (1 - x * x) * (1 + ya * y);
          dN(a, 0) = -x * (1 + ya * y);
          dN(a, 1) = 0.5 * ya * (1 - x * x);
        } else {
          N(a) = 0.5 * (1 + xa * x) * (1 - y * y);
          dN(a, 0) = 0.5 * xa * (1 - y * y);
          dN(a, 1) = -y * (1 + xa * x);
        }
      }
      break;
    }
    case ElementType::T6: {
      // gmsh order: (0,0), (1,0), (0,1), mid 01, mid 12, mid 20.
      const double l0 = 1 - x - y, l1 = x, l2 = y;
      N << l0 * (2 * l0 - 1), l1 * (2 * l1 - 1), l2 * (2 * l2 - 1), 4 * l0 * l1, 4 * l1 * l2,
          4 * l2 * l0;
      dN << -(4 * l0 - 1), -(4 * l0 - 1), 4 * l1 - 1, 0, 0, 4 * l2 - 1, 4 * (l0 - l1), -4 * l1,
          4 * l2, 4 * l1, -4 * l2, 4 * (l0 - l2);
      break;
    }
  }
}

void line_shape_functions(LineType type, double s, Eigen::VectorXd& N, Eigen::VectorXd& dN) {
  if (type == LineType::L2) {
    N.resize(2);
    dN.resize(2);
    N << 0.5 * (1 - s), 0.5 * (1 + s);
    dN << -0.5, 0.5;
  } else {
    N.resize(3);
    dN.resize(3);
    N << 0.5 * s * (s - 1), 0.5 * s * (s + 1), 1 - s * s;
    dN << s - 0.5, s + 0.5, -2 * s;
  }
}

}  // namespace femdem::fem
