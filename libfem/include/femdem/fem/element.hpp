#pragma once
// Reference elements: node layouts (gmsh order), shape functions and quadrature rules.
#include <array>
#include <string>
#include <vector>

#include "femdem/fem/types.hpp"

namespace femdem::fem {

/// Supported 2D continuum elements with their gmsh type numbers.
enum class ElementType { Q4 = 3, T6 = 9, Q8 = 16 };

/// Supported boundary (line) elements with their gmsh type numbers.
enum class LineType { L2 = 1, L3 = 8 };

int node_count(ElementType type);
int node_count(LineType type);
std::string to_string(ElementType type);
/// Parses "Q4", "Q8", "T6" (throws Error otherwise).
ElementType element_type_from_string(const std::string& name);

/// A quadrature point in reference coordinates with its weight.
struct QuadraturePoint {
  Vec2 xi;
  double weight;
};

/// 2x2 Gauss for quadrilaterals (as in the paper), 3-point interior rule for T6.
const std::vector<QuadraturePoint>& quadrature(ElementType type);

/// Shape functions N (size n) and their reference derivatives dN (n x 2) at xi.
void shape_functions(ElementType type, const Vec2& xi, Eigen::VectorXd& N, Eigen::MatrixXd& dN);

/// 1D shape functions on [-1, 1] for boundary lines (gmsh order: ends first, then middle).
void line_shape_functions(LineType type, double s, Eigen::VectorXd& N, Eigen::VectorXd& dN);

/// Gauss-Legendre points on [-1, 1].
std::vector<std::array<double, 2>> gauss_legendre(int n);

}  // namespace femdem::fem
