#pragma once
// One periodic REV under way: its state plus the workspace of a time step (forces, stress).
//
// Time integration: leapfrog. A step computes contact forces at positions s^n with the
// half-step velocities v^{n-1/2} (so the tangential increment belongs to the drift that just
// happened), picks the cell velocity gradient L^{n+1/2} (imposed, servo or F path), kicks the
// velocities, then moves the cell with the Cayley map of L dt (exact for a rigid spin) and the
// grains with s += dt h_mid^-1 v. Particle velocities are fluctuations about the affine field L x.
#include <Eigen/Dense>
#include <cstdint>

#include "femdem/dem/cell_control.hpp"
#include "femdem/dem/rev_state.hpp"

namespace femdem::dem {

class Rev {
 public:
  explicit Rev(RevState state);

  const RevState& state() const { return state_; }
  // Replace the whole state (restore a converged state, load a checkpoint).
  void set_state(const RevState& state);
  void set_material(const ContactMaterial& material);

  // Mixed strain/stress control for `steps` time steps.
  void advance(const CellControl& control, std::uint64_t steps);
  // Deformation-gradient control: F goes linearly from its current value to `target` in
  // `duration` (REV time units; at least one step), h = F h_reference remap at every step.
  void deform_to(const Eigen::Matrix2d& target, double duration);
  // Hold the cell fixed and let the grains relax until the unbalanced-force ratio and the
  // kinetic/elastic energy ratio are below the given tolerances. Returns the steps taken.
  std::uint64_t relax(double unbalanced_tolerance, double kinetic_tolerance,
                      std::uint64_t max_steps);

  // Love-Weber contact stress (tension positive, REV units) from the last force evaluation.
  const Eigen::Matrix2d& contact_stress() const { return contact_stress_; }
  // Mean |resultant force| on the grains over the mean contact force magnitude, last evaluation.
  double unbalanced_force_ratio() const;
  // Mean |resultant torque| over (mean contact force x mean radius), last evaluation.
  double unbalanced_torque_ratio() const;
  // Mean |f| of the touching contacts (normal spring, cohesion and tangential; no damping).
  double mean_contact_force() const;
  double kinetic_energy() const;
  // Elastic spring energy plus the cohesion potential -f_c delta of the cemented contacts.
  double potential_energy() const;
  // Spring energy alone (normal and tangential), the scale of the kinetic-energy ratio.
  double elastic_energy() const;
  double cell_area() const { return std::abs(state_.h.determinant()); }
  // Forces are those at the current positions (evaluated on construction and after each step).
  const Eigen::VectorXd& force_x() const { return force_x_; }
  const Eigen::VectorXd& force_y() const { return force_y_; }
  const Eigen::VectorXd& torque() const { return torque_; }
  // Minimum-image branch vector x_j - x_i.
  Eigen::Vector2d branch(std::uint32_t i, std::uint32_t j) const;
  // Number of touching contacts at the last force evaluation.
  std::size_t touching_contacts() const { return touching_; }

  // Move the energy ledger's origin here (work and dissipations to zero).
  void reset_energy_ledger();
  // Work on the cell minus (kinetic + potential change + dissipations + breakage), since the
  // ledger's origin, relative to the largest of those terms.
  double energy_balance_error() const;

  // Recompute forces for the present positions without moving (after editing the state).
  void evaluate_forces();

 private:
  void compute_forces();
  template <bool kTrackEnergy>
  void contact_loop();
  void update_cell_and_grains(const Eigen::Matrix2d& next_velocity_gradient,
                              const Eigen::Matrix2d* next_h);
  Eigen::Matrix2d servo_velocity_gradient(const CellControl& control);
  void maybe_rebuild_neighbours();
  void rebuild_neighbour_list();
  void refresh_pair_damping();
  void maybe_reduce_lattice();
  double contact_energy(bool with_cohesion) const;
  [[noreturn]] void refuse_deep_overlap() const;

  RevState state_;
  Eigen::VectorXd force_x_, force_y_, torque_;
  std::vector<double> pair_damping_;  // damping coefficient per pair, derived from the radii
  std::vector<double> inverse_mass_, inverse_inertia_;  // per grain, derived from the radii
  Eigen::Matrix2d build_h_inverse_ = Eigen::Matrix2d::Identity();
  double motion_bound_ = 0.0;  // upper bound of any grain's displacement since the build
  Eigen::Matrix2d contact_stress_ = Eigen::Matrix2d::Zero();
  double branch_stiffness_sum_ = 0.0;  // sum of kn |l|^2 over touching contacts (servo gain)
  double branch_damping_sum_ = 0.0;    // sum of c |l|^2 over touching contacts (servo gain cap)
  double overlap_excess_ = -1.0;       // deepest overlap - limit x radius sum (> 0: refused)
  std::size_t touching_ = 0;
  double max_radius_ = 0.0;
  double total_mass_ = 0.0;
};

}  // namespace femdem::dem
