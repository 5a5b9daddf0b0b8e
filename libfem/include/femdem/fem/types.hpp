#pragma once
// Small fixed-size types shared by the whole FEM library.
#include <Eigen/Dense>
#include <stdexcept>
#include <string>

namespace femdem::fem {

using Vec2 = Eigen::Vector2d;
/// In-plane 2x2 tensor (deformation gradient F, first Piola-Kirchhoff stress P, ...).
using Mat2 = Eigen::Matrix2d;
/// Fourth-order in-plane tensor A_iJkL stored as a 4x4 matrix, row 2*i+J, column 2*k+L.
/// Not assumed symmetric: the DEM tangent of the coupling layer is not.
using Mat4 = Eigen::Matrix4d;

/// Index of the pair (i, J) in a Mat4.
constexpr int pair_index(int i, int J) {
  return 2 * i + J;
}

/// Geometric description of the problem.
enum class Kinematics {
  small,  ///< geometrically linear: stress used as Cauchy stress on the reference geometry
  large   ///< total Lagrangian in F, first Piola-Kirchhoff stress, follower loads
};

/// Every error of the library: the message names the file, group, key or element concerned.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown by a material evaluation that cannot produce a response (e.g. J <= 0);
/// the Newton solver treats it as divergence and cuts the step.
class EvaluationFailure : public Error {
 public:
  using Error::Error;
};

}  // namespace femdem::fem
