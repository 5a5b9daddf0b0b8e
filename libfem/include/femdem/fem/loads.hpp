#pragma once
// Loads of a loading stage: imposed displacements, follower pressure, body force.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "femdem/fem/element.hpp"
#include "femdem/fem/types.hpp"

namespace femdem::fem {

/// One component of an imposed displacement, as an increment from the stage start:
/// u(tau) = u(stage start) + total * tau / duration + rate * tau.
/// An active component with total = rate = 0 holds the nodes where they are.
struct ImposedComponent {
  bool active = false;
  double total = 0.0;
  double rate = 0.0;
};

/// Imposed displacement on every node of a physical group (dimension 0, 1 or 2).
struct ImposedDisplacement {
  std::string group;
  std::array<ImposedComponent, 2> component;  ///< x, y
};

/// Imposed displacement of one node and component: u(tau) = u(stage start) + increment(tau).
/// Used for non-uniform fields (e.g. a prescribed rotation of the whole boundary).
struct ImposedNodeDisplacement {
  int node = 0;
  int component = 0;
  std::function<double(double tau)> increment;
};

/// Pressure on a 1D group, positive in compression (it pushes against the outward normal),
/// p(tau) = start + (end - start) tau / duration. In large-strain mode it follows the
/// deformed boundary and contributes its load stiffness to the Newton tangent.
struct PressureLoad {
  std::string group;
  double start = 0.0, end = 0.0;
};

/// Dead traction per unit reference length on a 1D group,
/// t(tau) = start + (end - start) tau / duration.
struct TractionLoad {
  std::string group;
  Vec2 start = Vec2::Zero(), end = Vec2::Zero();
};

/// Dead body force per unit reference area on a 2D group (empty group: the whole mesh).
struct BodyForce {
  std::string group;
  Vec2 value = Vec2::Zero();
};

/// Holds component `component` of an element formulation's node field (formulation.hpp) on
/// every field-carrying node of a group: value(tau) = value(stage start) + total * tau /
/// duration. Refused when the solver has no formulation or the component is out of range.
struct ImposedNodeField {
  std::string group;
  int component = 0;
  double total = 0.0;
};

/// One term of an indirect displacement control: weight times the mean of displacement
/// component `component` (0: x, 1: y) over the nodes of `group`.
struct ControlTerm {
  std::string group;
  int component = 0;
  double weight = 1.0;
};

/// How the increments of a stage are chosen (docs/fem.md, "Path following").
enum class PathControl {
  none,  ///< the stage parameter tau advances by the step size (load or displacement control)
  displacement,  ///< indirect displacement control: c(u) = sum of the terms grows by `increment`
  arc_length     ///< updated normal plane (Riks-Ramm) in the space of every displacement
};

/// Path following: tau (which scales every load and imposed displacement of the stage) becomes
/// an unknown of each increment, fixed by one linear constraint c . (u - u_n) = dl solved with
/// Newton (bordered: two solves with the same factorization). tau may then decrease, so the
/// response is followed through a peak and a snap-back. The stage's first increment runs at the
/// nominal step (it gives the direction and, by default, dl); the stage ends when tau reaches
/// its duration, the last increment(s) again at a fixed tau so that it ends exactly there.
struct PathFollowing {
  PathControl control = PathControl::none;
  std::vector<ControlTerm> terms;  ///< displacement control only
  /// dl of an increment (displacement control: in units of the terms; arc length: a length in
  /// displacement space). 0: the first increment's, scaled to the nominal step.
  double increment = 0.0;
  double max_growth = 1.0;  ///< dl may grow up to max_growth x its nominal value
  int max_increments = 0;   ///< Error beyond this many increments in the stage (0: 20 x increments)
};
std::string to_string(PathControl control);
PathControl path_control_from_string(const std::string& name);

/// A loading stage: `increments` nominal increments over `duration`.
struct Stage {
  std::string name = "stage";
  double duration = 1.0;
  int increments = 1;
  std::vector<ImposedDisplacement> displacements;
  std::vector<ImposedNodeDisplacement> node_displacements;
  std::vector<PressureLoad> pressures;
  std::vector<TractionLoad> tractions;
  std::vector<BodyForce> body_forces;
  std::vector<ImposedNodeField> node_fields;
  PathFollowing path_following;
};

/// Nodal force of a pressure p on one boundary line with current node positions x (domain on
/// the left of the node order), f_a = -p int N_a n ds, and optionally its derivative
/// df/dx (2n x 2n, index 2a+i) for the load stiffness. Exact 3-point Gauss rule.
void follower_pressure_force(LineType type, const std::vector<Vec2>& x, double p,
                             Eigen::VectorXd& f, Eigen::MatrixXd* dfdx);

}  // namespace femdem::fem
