// Quasi-static REV: sub-stepped cell path, Newton for the grains' equilibrium, return mapping of
// the contact status from each sub-step's start, damped dynamics only to cross instabilities.
#include "femdem/dem/static_equilibrium.hpp"

#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact_law.hpp"
#include "femdem/dem/error.hpp"
#include "neighbour_list.hpp"

namespace femdem::dem {

namespace {

// The start of a sub-step: its state, and each pair's minimum-image reduced branch there (kept
// through the sub-step, so that no image jumps while Newton moves the grains).
struct SubStepStart {
  const RevState& state;
  std::vector<Eigen::Vector2d> reduced_branch;
  explicit SubStepStart(const RevState& s) : state(s), reduced_branch(s.pair_first.size()) {
    for (std::size_t k = 0; k < s.pair_first.size(); ++k) {
      const std::uint32_t a = s.pair_first[k], b = s.pair_second[k];
      reduced_branch[k] = {detail::minimum_image(s.sx[b] - s.sx[a]),
                           detail::minimum_image(s.sy[b] - s.sy[a])};
    }
  }
};

// A contact's status in a sub-step: what return mapping gives at an iterate, or what Newton
// holds fixed while it solves the smooth problem of an active set.
enum Status : std::int8_t { kOpen = 0, kStick = 1, kSlidePositive = 2, kSlideNegative = 3 };

// The grains' unknowns relative to the sub-step's start, mapped affinely to the new cell:
// x_p = h s_p,start + w_p, and the rotation theta_p; y = (w_x, w_y, theta) per grain.
struct Evaluation {
  Eigen::VectorXd residual;  // net force (x, y) and torque per grain
  std::vector<double> tangential_force;
  std::vector<std::uint8_t> flags;
  std::vector<std::int8_t> natural;  // the status return mapping gives at this iterate
  std::size_t violations = 0;        // contacts whose held status differs from `natural`
  std::uint64_t broken_sliding = 0, broken_opening = 0;
  double mean_contact_force = 0.0;
  Eigen::Matrix2d force_branch_sum = Eigen::Matrix2d::Zero();  // sum f (x) l: -area x stress
  std::vector<Eigen::Triplet<double>> jacobian;                // d residual / d y (if asked)
};

// Forces at the iterate y. With `held`, every contact keeps that status (the smooth problem of
// an active set: a held contact's law is extended past its limits); without, return mapping.
void evaluate(const SubStepStart& start, const Eigen::Matrix2d& h, const Eigen::VectorXd& y,
              const std::vector<std::int8_t>* held, bool with_jacobian, Evaluation& out) {
  const RevState& s = start.state;
  const ContactMaterial& m = s.material;
  const std::size_t pairs = s.pair_first.size();
  out.residual.setZero(static_cast<Eigen::Index>(3 * s.size()));
  out.tangential_force.assign(pairs, 0.0);
  out.flags.assign(pairs, 0);
  out.natural.assign(pairs, kOpen);
  out.violations = 0;
  out.broken_sliding = out.broken_opening = 0;
  out.force_branch_sum.setZero();
  out.jacobian.clear();
  double contact_sum = 0.0;
  std::size_t touching = 0;
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::uint32_t a = s.pair_first[k], b = s.pair_second[k];
    const std::uint8_t before = s.pair_flags[k];
    const Eigen::Vector2d l_start = s.h * start.reduced_branch[k];
    const Eigen::Vector2d l =
        h * start.reduced_branch[k] + y.segment<2>(3 * b) - y.segment<2>(3 * a);
    const double dist = l.norm(), radius_sum = s.radius[a] + s.radius[b];
    const Eigen::Vector2d n = l / dist, t(-n.y(), n.x());
    const double overlap = radius_sum - dist;
    const double spin_slip = s.radius[a] * y(3 * a + 2) + s.radius[b] * y(3 * b + 2);
    const double trial =
        s.tangential_force[k] - m.tangential_stiffness * (t.dot(l - l_start) - spin_slip);
    const double limit = m.friction * m.normal_stiffness * overlap;
    const std::int8_t natural = !(dist < radius_sum)       ? kOpen
                                : std::abs(trial) <= limit ? kStick
                                : trial > 0.0              ? kSlidePositive
                                                           : kSlideNegative;
    out.natural[k] = natural;
    const std::int8_t status = held ? (*held)[k] : natural;
    out.violations += status != natural ? 1 : 0;
    const bool was_cemented = (before & kCemented) != 0;
    if (status == kOpen) {
      out.broken_opening += was_cemented ? 1 : 0;
      continue;
    }
    const bool sliding = status != kStick;
    const double ft = !sliding ? trial : status == kSlidePositive ? limit : -limit;
    const bool cemented = was_cemented && !sliding;
    out.broken_sliding += was_cemented && sliding ? 1 : 0;
    const double fn = m.normal_stiffness * overlap - (cemented ? m.cohesion_force : 0.0);
    out.tangential_force[k] = ft;
    out.flags[k] = static_cast<std::uint8_t>(kTouching | (cemented ? kCemented : 0) |
                                             (sliding ? kSliding : 0));
    const Eigen::Vector2d f = fn * n + ft * t;
    out.force_branch_sum += f * l.transpose();
    out.residual.segment<2>(3 * b) += f;
    out.residual.segment<2>(3 * a) -= f;
    out.residual(3 * a + 2) -= s.radius[a] * ft;
    out.residual(3 * b + 2) -= s.radius[b] * ft;
    contact_sum += std::hypot(fn, ft);
    ++touching;
    if (!with_jacobian) continue;
    // df = -K dl + g d(spin_slip), dl = dw_b - dw_a (docs/dem.md, "Static equilibrium"); the
    // torques -r ft need d ft itself, which is not t.df (t.dn = t.dl / |l| carries fn).
    Eigen::Matrix2d K = m.normal_stiffness * n * n.transpose() - (fn / dist) * t * t.transpose() +
                        (ft / dist) * n * t.transpose();
    Eigen::RowVector2d dft_dl;  // d ft / d dl
    double dft_dspin = 0.0;     // d ft / d spin_slip
    if (sliding) {
      dft_dl = -(status == kSlidePositive ? 1.0 : -1.0) * m.friction * m.normal_stiffness *
               n.transpose();
    } else {
      dft_dl = -m.tangential_stiffness * (1.0 - n.dot(l - l_start) / dist) * t.transpose();
      dft_dspin = m.tangential_stiffness;
    }
    K -= t * dft_dl;  // the tangential force's own change, along t
    const Eigen::Vector2d g = dft_dspin * t;
    Eigen::Matrix<double, 2, 6> df;  // over (w_a, theta_a, w_b, theta_b)
    df << K, g * s.radius[a], -K, g * s.radius[b];
    Eigen::Matrix<double, 1, 6> dft;
    dft << -dft_dl, dft_dspin * s.radius[a], dft_dl, dft_dspin * s.radius[b];
    Eigen::Matrix<double, 6, 6> block;
    block.row(0) = -df.row(0);
    block.row(1) = -df.row(1);
    block.row(2) = -s.radius[a] * dft;
    block.row(3) = df.row(0);
    block.row(4) = df.row(1);
    block.row(5) = -s.radius[b] * dft;
    const int base[2] = {static_cast<int>(3 * a), static_cast<int>(3 * b)};
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        out.jacobian.emplace_back(base[r / 3] + r % 3, base[c / 3] + c % 3, block(r, c));
  }
  out.mean_contact_force = touching ? contact_sum / static_cast<double>(touching) : 0.0;
}

struct Ratios {
  double force, torque;
};

Ratios ratios_of(const RevState& s, const Evaluation& e) {
  const std::size_t n = s.size();
  if (n == 0 || e.mean_contact_force == 0.0) return {0.0, 0.0};
  double force = 0.0, torque = 0.0, radii = 0.0;
  for (std::size_t p = 0; p < n; ++p) {
    force += std::hypot(e.residual(3 * p), e.residual(3 * p + 1));
    torque += std::abs(e.residual(3 * p + 2));
    radii += s.radius[p];
  }
  return {force / static_cast<double>(n) / e.mean_contact_force,
          torque / (e.mean_contact_force * radii)};
}

bool balanced(const RevState& s, const Evaluation& e, double tolerance) {
  const Ratios r = ratios_of(s, e);
  return r.force <= tolerance && r.torque <= tolerance;
}

// Newton with a backtracking line search on |residual|, the statuses `held` (or return mapping
// when null). Returns false when it stalls or runs out of iterations.
bool newton_pass(const SubStepStart& start, const Eigen::Matrix2d& h, const StaticOptions& options,
                 const std::vector<std::int8_t>* held, int max_iterations, Eigen::VectorXd& y,
                 Evaluation& e, int& iterations) {
  const RevState& s = start.state;
  const int dofs = static_cast<int>(3 * s.size());
  // Rattlers and the uniform translation have no stiffness: a tiny spring on the step (not on
  // the residual, so the equilibrium found is unchanged) keeps the matrix regular.
  const double tiny = 1e-9 * s.material.normal_stiffness;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  evaluate(start, h, y, held, true, e);
  for (int iteration = 0;; ++iteration) {
    if (balanced(s, e, options.unbalanced_tolerance)) return true;
    if (iteration == max_iterations) return false;
    ++iterations;
    for (int p = 0; p < dofs; ++p) {
      const double radius = s.radius[static_cast<std::size_t>(p / 3)];
      e.jacobian.emplace_back(p, p, -tiny * (p % 3 == 2 ? radius * radius : 1.0));
    }
    Eigen::SparseMatrix<double> J(dofs, dofs);
    J.setFromTriplets(e.jacobian.begin(), e.jacobian.end());
    lu.compute(J);
    if (lu.info() != Eigen::Success) return false;
    const Eigen::VectorXd step = lu.solve(-e.residual);
    if (!step.allFinite()) return false;
    const double norm = e.residual.norm();
    Evaluation trial;
    double alpha = 1.0;
    for (int cut = 0;; ++cut, alpha *= 0.5) {
      if (cut == 12) return false;
      evaluate(start, h, y + alpha * step, held, true, trial);
      if (trial.residual.norm() < (1.0 - 1e-4 * alpha) * norm) break;
    }
    y += alpha * step;
    std::swap(e, trial);
  }
}

// Return-mapping Newton first; when it stalls on the kinks of the friction law (a contact
// flipping between stick and slip), an active set: statuses held, the smooth problem solved,
// the statuses that disagree with return mapping there switched, until none does.
bool newton(const SubStepStart& start, const Eigen::Matrix2d& h, const StaticOptions& options,
            Eigen::VectorXd& y, Evaluation& e, int& iterations) {
  constexpr int kFreeIterations = 6, kActiveSetRounds = 12;
  if (newton_pass(start, h, options, nullptr, kFreeIterations, y, e, iterations)) return true;
  std::vector<std::int8_t> held = e.natural;
  for (int round = 0; round < kActiveSetRounds; ++round) {
    Evaluation smooth;
    if (!newton_pass(start, h, options, &held, options.max_newton_iterations, y, smooth,
                     iterations))
      return false;
    evaluate(start, h, y, nullptr, false, e);
    if (smooth.violations == 0 || balanced(start.state, e, options.unbalanced_tolerance))
      return balanced(start.state, e, options.unbalanced_tolerance);
    held = smooth.natural;
  }
  return false;
}

// A reduced coordinate back into [0, 1) (Newton may move a grain across a face).
double wrapped(double s) {
  s -= std::floor(s);
  return s < 1.0 ? s : 0.0;
}

// Put the equilibrium found into the state: positions, contact history, no motion.
void commit(RevState& s, const SubStepStart& start, const Eigen::Matrix2d& h,
            const Eigen::VectorXd& y, const Evaluation& e,
            const Eigen::Matrix2d& start_force_branch_sum) {
  const Eigen::Matrix2d h_inverse = h.inverse();
  RevState next = start.state;
  next.h = h;
  for (std::size_t p = 0; p < next.size(); ++p) {
    const Eigen::Vector2d ds = h_inverse * y.segment<2>(3 * p);
    next.sx[p] = wrapped(next.sx[p] + ds.x());
    next.sy[p] = wrapped(next.sy[p] + ds.y());
  }
  std::fill(next.vx.begin(), next.vx.end(), 0.0);
  std::fill(next.vy.begin(), next.vy.end(), 0.0);
  std::fill(next.omega.begin(), next.omega.end(), 0.0);
  next.velocity_gradient.setZero();
  next.tangential_force = e.tangential_force;
  next.pair_flags = e.flags;
  next.broken_by_sliding += e.broken_sliding;
  next.broken_by_opening += e.broken_opening;
  // Work on the cell over the sub-step, trapezoidal in the stress as the time stepping's:
  // area sigma = -sum f (x) l at both ends, L dt = (h - h_start) h_mid^-1. (The ledger's other
  // terms, dissipation and breakage, are not advanced by a static solve.)
  const Eigen::Matrix2d L_dt = (h - start.state.h) * (0.5 * (h + start.state.h)).inverse();
  next.energy.work_on_cell -=
      0.5 * (start_force_branch_sum + e.force_branch_sum).cwiseProduct(L_dt).sum();
  s = std::move(next);
}

double max_radius_of(const RevState& s) {
  return s.size() ? *std::max_element(s.radius.begin(), s.radius.end()) : 0.0;
}

class QuasiStaticPath {
 public:
  QuasiStaticPath(RevState state, const StaticOptions& options)
      : state_(std::move(state)), options_(options), max_radius_(max_radius_of(state_)) {}

  // Equilibrium at the cell h, from the present state; false when Newton fails.
  bool solve_at(const Eigen::Matrix2d& h) {
    // The list must hold every pair that can touch during the sub-step: rebuild when the
    // affine move to h could bring a pair not in it into contact.
    RevState moved = state_;
    moved.h = h;
    if (detail::neighbour_list_stale(moved, max_radius_))
      detail::build_neighbour_list(state_, max_radius_);
    for (int pass = 0; pass < 4; ++pass) {
      const SubStepStart start(state_);
      Eigen::VectorXd y = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * state_.size()));
      Evaluation at_start, e;
      evaluate(start, state_.h, y, nullptr, false, at_start);
      if (!newton(start, h, options_, y, e, report_.newton_iterations)) return false;
      commit(state_, start, h, y, e, at_start.force_branch_sum);
      if (!detail::neighbour_list_stale(state_, max_radius_)) return true;
      // The grains moved far enough that a pair outside the list may touch: rebuild and solve
      // again at the same cell from the state just found.
      detail::build_neighbour_list(state_, max_radius_);
    }
    return false;
  }

  // Sub-step from F_a (the present state) to F_b, halving on failure, crossing when halved out.
  void follow(const Eigen::Matrix2d& F_a, const Eigen::Matrix2d& F_b, int depth) {
    const RevState before = state_;
    const Eigen::Matrix2d h =
        F_a == F_b ? state_.h
                   : Eigen::Matrix2d(F_b * state_.h_reference * state_.remap.cast<double>());
    if (solve_at(h)) {
      ++report_.substeps;
      return;
    }
    state_ = before;
    if (F_a != F_b && depth < options_.max_halvings) {
      ++report_.halvings;
      const Eigen::Matrix2d F_mid = 0.5 * (F_a + F_b);
      follow(F_a, F_mid, depth + 1);
      follow(F_mid, F_b, depth + 1);
      return;
    }
    cross(F_a, F_b);
  }

  // No equilibrium near the start at F_b: damped dynamics moves the cell from F_a to F_b (so
  // that the contacts' tangential history follows the motion) and relaxes at F_b until Newton
  // can take over from the state it reaches.
  void cross(const Eigen::Matrix2d& F_a, const Eigen::Matrix2d& F_b) {
    ++report_.crossings;
    Rev dynamic(state_);
    const Eigen::Matrix2d h_start = state_.h;
    const Eigen::Matrix2d area_stress_start = dynamic.cell_area() * dynamic.contact_stress();
    constexpr double kCrossingSteps = 200;  // strain per step: a sub-step / 200
    if (F_a != F_b) {
      dynamic.deform_to(F_b, kCrossingSteps * state_.time_step);
      report_.crossing_steps += static_cast<std::uint64_t>(kCrossingSteps);
    }
    const Eigen::Matrix2d h = dynamic.state().h;
    std::uint64_t budget = options_.max_crossing_steps;
    for (double tolerance = options_.crossing_tolerance;; tolerance *= 0.1) {
      const std::uint64_t taken = dynamic.relax(tolerance, 1e300, budget);
      report_.crossing_steps += taken;
      budget -= taken;
      state_ = dynamic.state();
      if (solve_at(h)) break;
      if (budget == 0 || tolerance < options_.unbalanced_tolerance) {
        std::ostringstream msg;
        const Eigen::Matrix2d F = deformation_gradient(state_);
        msg << "quasi-static REV: no equilibrium found at F = [" << F(0, 0) << ' ' << F(0, 1)
            << "; " << F(1, 0) << ' ' << F(1, 1) << "] after " << report_.crossing_steps
            << " steps of damped dynamics (max_crossing_steps " << options_.max_crossing_steps
            << ")";
        throw DemError(msg.str());
      }
      dynamic.set_state(state_);
    }
    if (!state_.track_energy) {
      // Without the ledger the dynamics did not count the work on the cell: the trapezoid of
      // the sub-step, as for a static one.
      const Rev end(state_);
      const Eigen::Matrix2d L_dt = (h - h_start) * (0.5 * (h + h_start)).inverse();
      state_.energy.work_on_cell +=
          0.5 *
          (area_stress_start + end.cell_area() * end.contact_stress()).cwiseProduct(L_dt).sum();
    }
    ++report_.substeps;
  }

  void maybe_reduce_lattice() {
    if (detail::reduce_lattice(state_)) detail::build_neighbour_list(state_, max_radius_);
  }

  RevState& state() { return state_; }
  StaticReport& report() { return report_; }

 private:
  RevState state_;
  StaticOptions options_;
  double max_radius_;
  StaticReport report_;
};

StaticReport finish(Rev& rev, QuasiStaticPath& path) {
  rev.set_state(path.state());
  StaticReport report = path.report();
  report.force_ratio = rev.unbalanced_force_ratio();
  report.torque_ratio = rev.unbalanced_torque_ratio();
  return report;
}

}  // namespace

StaticReport deform_quasi_statically(Rev& rev, const Eigen::Matrix2d& target,
                                     const StaticOptions& options) {
  const Eigen::Matrix2d start = deformation_gradient(rev.state());
  const double change = (target - start).norm();  // Frobenius: the same in every frame
  const int substeps =
      std::max(1, static_cast<int>(std::ceil(change / options.max_substep_strain - 1e-9)));
  QuasiStaticPath path(rev.state(), options);
  for (int k = 1; k <= substeps; ++k) {
    const Eigen::Matrix2d F_a = start + (double(k - 1) / substeps) * (target - start);
    const Eigen::Matrix2d F_b =
        k == substeps ? target : start + (double(k) / substeps) * (target - start);
    path.follow(F_a, F_b, 0);
    path.maybe_reduce_lattice();
  }
  return finish(rev, path);
}

StaticReport equilibrate(Rev& rev, const StaticOptions& options) {
  QuasiStaticPath path(rev.state(), options);
  const Eigen::Matrix2d F = deformation_gradient(rev.state());
  path.follow(F, F, 0);
  return finish(rev, path);
}

}  // namespace femdem::dem
