#include "femdem/dem/rev.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "femdem/dem/error.hpp"
#include "contact_law.hpp"
#include "contact_loop.hpp"
#include "grain_motion.hpp"
#include "femdem/dem/contact_kernel.hpp"
#include "neighbour_list.hpp"

namespace femdem::dem {

namespace {

// Largest gain of the stress servo's instantaneous loop through the viscous contact forces
// (see Rev::servo_velocity_gradient); below 1 it is stable, one half leaves a margin.
constexpr double kMaxViscousLoopGain = 0.5;
// Deepest overlap the contact law is trusted with, as a fraction of the pair's radius sum (half
// a radius between equal disks). The linear law assumes small overlaps; beyond this a disk is
// deep inside its neighbour, the minimum-image cutoff may miss partners and the "stress" is
// meaningless, so the run stops with a diagnosis instead of continuing silently.
constexpr double kMaxOverlapFraction = 0.25;

// Cayley map (I - dt L/2)^-1 (I + dt L/2): second order, and exactly orthogonal for a spin.
Eigen::Matrix2d cayley_step(const Eigen::Matrix2d& velocity_gradient, double dt) {
  const Eigen::Matrix2d half = 0.5 * dt * velocity_gradient;
  return (Eigen::Matrix2d::Identity() - half).inverse() * (Eigen::Matrix2d::Identity() + half);
}

void check_finite(const RevState& state, const Eigen::Matrix2d& stress) {
  if (!stress.allFinite() || !state.h.allFinite()) {
    std::ostringstream msg;
    msg << "REV blew up at step " << state.steps
        << " (non-finite stress or cell): the time step is too large for the stiffness or the "
           "imposed rate is extreme; lower dt_fraction or the inertial number";
    throw DemError(msg.str());
  }
}

}  // namespace

std::size_t RevState::memory_bytes() const {
  const std::size_t grain_doubles = radius.size() + sx.size() + sy.size() + vx.size() + vy.size() +
                                    omega.size() + build_sx.size() + build_sy.size();
  return sizeof(RevState) + grain_doubles * sizeof(double) +
         (pair_first.size() + pair_second.size()) * sizeof(std::uint32_t) +
         tangential_force.size() * sizeof(double) + pair_flags.size();
}

Eigen::Matrix2d deformation_gradient(const RevState& state) {
  return state.h * state.remap.cast<double>().inverse() * state.h_reference.inverse();
}

RevState rotated(const RevState& state, const Eigen::Matrix2d& R, RotationReference reference) {
  RevState out = state;
  out.h = R * state.h;
  out.build_h = R * state.build_h;
  if (reference == RotationReference::kRotate) out.h_reference = R * state.h_reference;
  out.velocity_gradient = R * state.velocity_gradient * R.transpose();
  for (std::size_t i = 0; i < state.size(); ++i) {
    const Eigen::Vector2d v = R * Eigen::Vector2d(state.vx[i], state.vy[i]);
    out.vx[i] = v.x();
    out.vy[i] = v.y();
  }
  return out;
}

Rev::Rev(RevState state) {
  set_state(state);
}

void Rev::set_state(const RevState& state) {
  state_ = state;
  const std::size_t n = state_.size();
  if (state_.sx.size() != n || state_.sy.size() != n || state_.vx.size() != n ||
      state_.vy.size() != n || state_.omega.size() != n)
    throw DemError("REV state is inconsistent: grain arrays of different lengths");
  if (state_.time_step <= 0.0) throw DemError("REV state has no positive time step");
  max_radius_ = n ? *std::max_element(state_.radius.begin(), state_.radius.end()) : 0.0;
  total_mass_ = 0.0;
  for (double radius : state_.radius) total_mass_ += grain_mass(radius);
  force_x_.setZero(n);
  force_y_.setZero(n);
  torque_.setZero(n);
  if (state_.pair_first.size() != state_.pair_second.size() ||
      state_.tangential_force.size() != state_.pair_first.size() ||
      state_.pair_flags.size() != state_.pair_first.size() || state_.build_sx.size() != n)
    detail::build_neighbour_list(state_, max_radius_);
  refresh_pair_damping();
  build_h_inverse_ = state_.build_h.inverse();
  motion_bound_ = detail::max_displacement_since_build(state_);
  inverse_mass_.resize(n);
  inverse_inertia_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = state_.radius[i];
    inverse_mass_[i] = 1.0 / grain_mass(r);
    inverse_inertia_[i] = 2.0 * inverse_mass_[i] / (r * r);
  }
  evaluate_forces();
}

void Rev::set_material(const ContactMaterial& material) {
  state_.material = material;
  refresh_pair_damping();
  evaluate_forces();
}

void Rev::evaluate_forces() {
  // Forces of a state are a function of it: evaluate without letting the history advance.
  const std::vector<double> tangential = state_.tangential_force;
  const std::vector<std::uint8_t> flags = state_.pair_flags;
  const EnergyLedger ledger = state_.energy;
  const auto broken = std::make_pair(state_.broken_by_sliding, state_.broken_by_opening);
  const double dt = state_.time_step;
  state_.time_step = 0.0;  // zero tangential increment and zero dissipation
  compute_forces();
  state_.time_step = dt;
  state_.tangential_force = tangential;
  state_.pair_flags = flags;
  state_.energy = ledger;
  state_.broken_by_sliding = broken.first;
  state_.broken_by_opening = broken.second;
}

// The contact loop: ~75-95 % of the cost of a step, scalar or AVX-512 (contact_loop.hpp: the
// same bits either way). Forces accumulate in list order, so the sums do not depend on when
// the list was built (non-touching pairs add nothing).
void Rev::compute_forces() {
  if (state_.track_energy)
    contact_loop<true>();
  else
    contact_loop<false>();
}

template <bool kTrackEnergy>
void Rev::contact_loop() {
  force_x_.setZero();
  force_y_.setZero();
  torque_.setZero();
  const detail::ContactLoopInput input{state_.sx.data(),
                                       state_.sy.data(),
                                       state_.vx.data(),
                                       state_.vy.data(),
                                       state_.omega.data(),
                                       state_.radius.data(),
                                       pair_damping_.data(),
                                       state_.pair_first.data(),
                                       state_.pair_second.data(),
                                       state_.tangential_force.data(),
                                       state_.pair_flags.data(),
                                       state_.radius.size(),
                                       state_.pair_first.size(),
                                       state_.h(0, 0),
                                       state_.h(0, 1),
                                       state_.h(1, 0),
                                       state_.h(1, 1),
                                       state_.velocity_gradient(0, 0),
                                       state_.velocity_gradient(0, 1),
                                       state_.velocity_gradient(1, 0),
                                       state_.velocity_gradient(1, 1),
                                       state_.time_step,
                                       detail::ContactConstants(state_.material, state_.time_step),
                                       kMaxOverlapFraction};
  detail::ContactLoopSums sums;
  if (active_contact_kernel() == ContactKernel::avx512)
    detail::contact_loop_avx512<kTrackEnergy>(input, force_x_.data(), force_y_.data(),
                                              torque_.data(), sums);
  else
    detail::contact_loop_scalar<kTrackEnergy>(input, force_x_.data(), force_y_.data(),
                                              torque_.data(), sums);
  const double inv_area = 1.0 / std::abs(state_.h.determinant());
  contact_stress_ << -sums.s00 * inv_area, -sums.s01 * inv_area, -sums.s10 * inv_area,
      -sums.s11 * inv_area;
  branch_stiffness_sum_ = state_.material.normal_stiffness * sums.branch_sum;
  branch_damping_sum_ = sums.damping_branch_sum;
  touching_ = sums.touching;
  state_.energy.friction_dissipated += sums.friction_loss;
  state_.energy.damping_dissipated += sums.damping_loss;
  state_.energy.breakage_released += sums.breakage;
  state_.broken_by_sliding += sums.broken_sliding;
  state_.broken_by_opening += sums.broken_opening;
  overlap_excess_ = sums.overlap_excess;
}

void Rev::refuse_deep_overlap() const {
  double worst = 0.0;
  for (std::size_t k = 0; k < state_.pair_first.size(); ++k) {
    const std::uint32_t i = state_.pair_first[k], j = state_.pair_second[k];
    const double rsum = state_.radius[i] + state_.radius[j];
    worst = std::max(worst, (rsum - branch(i, j).norm()) / rsum);
  }
  std::ostringstream msg;
  msg << "REV contact overlap reached " << worst << " of the sum of the radii at step "
      << state_.steps << " (limit " << kMaxOverlapFraction
      << "): the disks interpenetrate too deeply for the linear contact law; the contacts are too "
         "soft for the stress reached (raise kappa = kn/sigma2) or the imposed compression is "
         "more than the packing can take (lower the imposed strain)";
  throw DemError(msg.str());
}

void Rev::rebuild_neighbour_list() {
  detail::build_neighbour_list(state_, max_radius_);
  refresh_pair_damping();
  build_h_inverse_ = state_.build_h.inverse();
  motion_bound_ = 0.0;
}

void Rev::refresh_pair_damping() {
  pair_damping_.resize(state_.pair_first.size());
  for (std::size_t k = 0; k < pair_damping_.size(); ++k)
    pair_damping_[k] = detail::damping_coefficient(
        state_.material, state_.radius[state_.pair_first[k]], state_.radius[state_.pair_second[k]]);
}

Eigen::Matrix2d Rev::servo_velocity_gradient(const CellControl& control) {
  // PI servo per stress-controlled component. The gain follows the current stiffness of the
  // contact network (C ~ 3/8 sum kn l^2 / S for an isotropic network) and the closed-loop time
  // constant is `servo_periods` elastic wave periods of the cell, so the loop is neither lazy
  // on a stiff packing nor unstable on a soft one; the integral term removes the lag under a
  // steady imposed rate (the biaxial test's dilatancy).
  const double area = cell_area();
  const double modulus = std::max(0.375 * branch_stiffness_sum_ / area, 1e-3);
  const double wave_period = std::sqrt(total_mass_ / modulus);
  double tau = control.servo_periods * wave_period;
  double proportional = 1.0 / (modulus * tau);
  // The viscous contact forces answer the cell's rate at once (sigma_damping ~ -eta L, eta the
  // viscous analogue of the modulus), and the servo sees that answer one step later: through
  // them alone L_next = -Kp eta L, which flips sign every step and grows once Kp eta > 1. That
  // happened in small or soft REVs (20-100 grains, tau ~ the contact damping time): the cell
  // rattled, pumped energy into the grains and the energy ledger broke by 4-60 %. The gain is
  // capped so that this loop stays at or below one half (then tau is the effective one).
  const double viscous_modulus = 0.375 * branch_damping_sum_ / area;
  if (proportional * viscous_modulus > kMaxViscousLoopGain) {
    proportional = kMaxViscousLoopGain / viscous_modulus;
    tau = 1.0 / (modulus * proportional);
  }
  const double integral_gain = proportional / (2.0 * tau);
  const double dt = state_.time_step;
  const Eigen::Matrix2d& sigma = contact_stress_;
  const std::array<double, 3> measured{sigma(0, 0), sigma(1, 1), 0.5 * (sigma(0, 1) + sigma(1, 0))};
  std::array<double, 3> rate{};
  for (int c = 0; c < 3; ++c) {
    if (control.mode[c] == ControlMode::kStrainRate) {
      rate[c] = control.strain_rate[c];
      continue;
    }
    const double error = control.target_stress[c] - measured[c];
    double& memory = state_.controller.integral(c);
    // Anti-windup: integrate only while the proportional part is not saturated (far from the
    // target, e.g. compacting a loose gas), and never beyond what the rate bound can use.
    if (std::abs(proportional * error) < control.max_rate) memory += error * dt;
    const double memory_bound = control.max_rate / integral_gain;
    memory = std::clamp(memory, -memory_bound, memory_bound);
    rate[c] = std::clamp(proportional * error + integral_gain * memory, -control.max_rate,
                         control.max_rate);
  }
  Eigen::Matrix2d velocity_gradient;
  velocity_gradient << rate[0], rate[2] + control.spin, rate[2] - control.spin, rate[1];
  return velocity_gradient;
}

void Rev::update_cell_and_grains(const Eigen::Matrix2d& next_velocity_gradient,
                                 const Eigen::Matrix2d* next_h) {
  const double dt = state_.time_step;
  const std::size_t n = state_.size();
  // Work on the cell, trapezoidal in L around the stress at positions n.
  const double area = cell_area();
  const Eigen::Matrix2d mean_l = 0.5 * (state_.velocity_gradient + next_velocity_gradient);
  state_.energy.work_on_cell += area * (contact_stress_.cwiseProduct(mean_l)).sum() * dt;

  // Kick, with the per-grain inverse mass and inertia of the workspace.
  detail::kick(n, dt, force_x_.data(), force_y_.data(), torque_.data(), inverse_mass_.data(),
               inverse_inertia_.data(), state_.vx.data(), state_.vy.data(), state_.omega.data());
  // Drift: cell, then grains in reduced coordinates with the mid-step cell.
  const Eigen::Matrix2d h_next =
      next_h ? *next_h : Eigen::Matrix2d(cayley_step(next_velocity_gradient, dt) * state_.h);
  const Eigen::Matrix2d mid_inverse = (0.5 * (state_.h + h_next)).inverse();
  state_.h = h_next;
  state_.velocity_gradient = next_velocity_gradient;
  const Eigen::Matrix2d drift_map = mid_inverse * dt;
  const double max_speed2 =
      detail::drift(n, drift_map(0, 0), drift_map(0, 1), drift_map(1, 0), drift_map(1, 1),
                    state_.vx.data(), state_.vy.data(), state_.sx.data(), state_.sy.data());
  // Bound on how far any grain moved since the list was built (1 % margin for the change of
  // cell between h_mid and h in the exact test).
  motion_bound_ += 1.01 * std::sqrt(max_speed2) * dt;
  state_.time += dt;
  ++state_.steps;
  maybe_reduce_lattice();
  maybe_rebuild_neighbours();
  compute_forces();
  check_finite(state_, contact_stress_);
  // Checked when the REV moves, not when forces are evaluated for a given configuration (a
  // state under test or a tangent probe may overlap deeply without being run).
  if (overlap_excess_ > 0.0) refuse_deep_overlap();
}

void Rev::maybe_reduce_lattice() {
  if (detail::reduce_lattice(state_)) rebuild_neighbour_list();
}

void Rev::maybe_rebuild_neighbours() {
  // Cheap test first: the accumulated speed bound and the affine strain since the build. Only
  // when it cannot exclude a new contact is the exact per-grain test run; it decides, and its
  // measured displacement replaces the bound. (When the list is rebuilt does not change the
  // results: forces add up in sorted pair order and non-touching pairs add nothing.)
  const double strain = (state_.h * build_h_inverse_ - Eigen::Matrix2d::Identity()).norm();
  const double cutoff_max = 2.0 * max_radius_ + state_.skin;
  if (2.0 * motion_bound_ + strain * cutoff_max < state_.skin) return;
  if (detail::neighbour_list_stale(state_, max_radius_))
    rebuild_neighbour_list();
  else
    motion_bound_ = detail::max_displacement_since_build(state_);
}

void Rev::advance(const CellControl& control, std::uint64_t steps) {
  for (std::uint64_t s = 0; s < steps; ++s) {
    const Eigen::Matrix2d next = servo_velocity_gradient(control);
    update_cell_and_grains(next, nullptr);
  }
}

void Rev::deform_to(const Eigen::Matrix2d& target, double duration) {
  const Eigen::Matrix2d start = deformation_gradient(state_);
  const double dt = state_.time_step;
  const std::uint64_t steps =
      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(duration / dt - 1e-9)));
  for (std::uint64_t s = 1; s <= steps; ++s) {
    const double fraction = static_cast<double>(s) / static_cast<double>(steps);
    const Eigen::Matrix2d f = start + fraction * (target - start);
    // Recomputed from F at every step (not accumulated), so F is exact at the end; the remap
    // may change inside the loop.
    const Eigen::Matrix2d h_next = f * state_.h_reference * state_.remap.cast<double>();
    const Eigen::Matrix2d velocity_gradient =
        (h_next - state_.h) * (0.5 * (h_next + state_.h)).inverse() / dt;
    update_cell_and_grains(velocity_gradient, &h_next);
  }
}

std::uint64_t Rev::relax(double unbalanced_tolerance, double kinetic_tolerance,
                         std::uint64_t max_steps) {
  CellControl fixed;  // all strain rates zero
  std::uint64_t taken = 0;
  const std::uint64_t check_every = 50;
  while (taken < max_steps) {
    if (unbalanced_force_ratio() <= unbalanced_tolerance &&
        kinetic_energy() <= kinetic_tolerance * std::max(elastic_energy(), 1e-300))
      break;
    const std::uint64_t chunk = std::min(check_every, max_steps - taken);
    advance(fixed, chunk);
    taken += chunk;
  }
  return taken;
}

double Rev::unbalanced_force_ratio() const {
  const std::size_t n = state_.size();
  if (touching_ == 0 || n == 0) return 0.0;
  double resultant = 0.0;
  for (std::size_t i = 0; i < n; ++i) resultant += std::hypot(force_x_[i], force_y_[i]);
  return (resultant / static_cast<double>(n)) / mean_contact_force();
}

double Rev::unbalanced_torque_ratio() const {
  const std::size_t n = state_.size();
  if (touching_ == 0 || n == 0) return 0.0;
  double resultant = 0.0, radii = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    resultant += std::abs(torque_[i]);
    radii += state_.radius[i];
  }
  return resultant / (mean_contact_force() * radii);
}

double Rev::mean_contact_force() const {
  // From the stored history and the geometry (damping left out).
  double contact = 0.0;
  const ContactMaterial& mat = state_.material;
  for (std::size_t k = 0; k < state_.pair_first.size(); ++k) {
    if (!(state_.pair_flags[k] & kTouching)) continue;
    const std::uint32_t i = state_.pair_first[k], j = state_.pair_second[k];
    const double overlap = state_.radius[i] + state_.radius[j] - branch(i, j).norm();
    const double normal = mat.normal_stiffness * overlap -
                          ((state_.pair_flags[k] & kCemented) ? mat.cohesion_force : 0.0);
    contact += std::hypot(normal, state_.tangential_force[k]);
  }
  return touching_ ? contact / static_cast<double>(touching_) : 0.0;
}

Eigen::Vector2d Rev::branch(std::uint32_t i, std::uint32_t j) const {
  const double dsx = detail::minimum_image(state_.sx[j] - state_.sx[i]);
  const double dsy = detail::minimum_image(state_.sy[j] - state_.sy[i]);
  return state_.h * Eigen::Vector2d(dsx, dsy);
}

double Rev::kinetic_energy() const {
  // Velocities are stored at half steps; the kinetic energy that goes with the positions (and
  // the potential energy) of step n uses v^n = v^{n-1/2} + dt/2 F^n / m.
  const double half_dt = 0.5 * state_.time_step;
  double energy = 0.0;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    const double r = state_.radius[i];
    const double m = grain_mass(r);
    const double vx = state_.vx[i] + half_dt * force_x_[i] / m;
    const double vy = state_.vy[i] + half_dt * force_y_[i] / m;
    const double omega = state_.omega[i] + half_dt * torque_[i] / grain_inertia(r);
    energy += 0.5 * m * (vx * vx + vy * vy) + 0.5 * grain_inertia(r) * omega * omega;
  }
  return energy;
}

double Rev::potential_energy() const {
  return contact_energy(true);
}
double Rev::elastic_energy() const {
  return contact_energy(false);
}

double Rev::contact_energy(bool with_cohesion) const {
  const ContactMaterial& mat = state_.material;
  double energy = 0.0;
  for (std::size_t k = 0; k < state_.pair_first.size(); ++k) {
    if (!(state_.pair_flags[k] & kTouching)) continue;
    const std::uint32_t i = state_.pair_first[k], j = state_.pair_second[k];
    const double overlap = state_.radius[i] + state_.radius[j] - branch(i, j).norm();
    if (overlap <= 0.0) continue;
    energy += 0.5 * mat.normal_stiffness * overlap * overlap;
    if (mat.tangential_stiffness > 0.0)
      energy +=
          0.5 * state_.tangential_force[k] * state_.tangential_force[k] / mat.tangential_stiffness;
    if (with_cohesion && (state_.pair_flags[k] & kCemented)) energy -= mat.cohesion_force * overlap;
  }
  return energy;
}

void Rev::reset_energy_ledger() {
  state_.energy = EnergyLedger{};
  state_.energy.initial_kinetic = kinetic_energy();
  state_.energy.initial_potential = potential_energy();
}

double Rev::energy_balance_error() const {
  const EnergyLedger& e = state_.energy;
  const double kinetic_change = kinetic_energy() - e.initial_kinetic;
  const double potential_change = potential_energy() - e.initial_potential;
  const double stored = kinetic_change + potential_change + e.friction_dissipated +
                        e.damping_dissipated + e.breakage_released;
  const double scale = std::max({std::abs(e.work_on_cell), std::abs(potential_change),
                                 e.friction_dissipated + e.damping_dissipated, 1e-300});
  return (e.work_on_cell - stored) / scale;
}

}  // namespace femdem::dem
