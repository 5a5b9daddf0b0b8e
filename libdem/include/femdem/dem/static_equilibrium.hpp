#pragma once
// Quasi-static deformation of an REV (docs/dem.md, "Static equilibrium"): the cell follows the
// straight path F_n -> F in sub-steps, and after each one the grains' displacements and
// rotations are solved by Newton for equilibrium (every grain's net force and torque zero) with
// the contact network's stiffness. Contact status (open / closed, stick / slip, cemented /
// broken) is updated by return mapping from the sub-step's start at every iterate, so the path
// dependence of friction and breakage is followed sub-step by sub-step. Where no equilibrium is
// found nearby (a sub-step halved max_halvings times still fails: a micro-instability of the
// contact network), damped dynamics at the fixed cell crosses to the next equilibrium, which
// Newton then polishes to the same tolerance. No time step, inertial number or rate enters an
// answer found without crossings; the answer is a function of (start state, F, options).
#include <Eigen/Dense>
#include <cstdint>

#include "femdem/dem/rev.hpp"

namespace femdem::dem {

struct StaticOptions {
  // Equilibrium: mean |net force| / mean |contact force| and mean |net torque| / (mean |contact
  // force| x mean radius) at most this, as Rev::unbalanced_force_ratio and
  // Rev::unbalanced_torque_ratio measure them.
  double unbalanced_tolerance = 1e-6;
  // Largest |F_b - F_a| (Frobenius norm, frame-free) of one sub-step, before halvings.
  double max_substep_strain = 2.5e-4;
  int max_newton_iterations = 25;
  int max_halvings = 6;
  // Damped dynamics that crosses an instability: at most this many time steps per crossing,
  // stopped once the unbalanced-force ratio is below crossing_tolerance (Newton takes over).
  std::uint64_t max_crossing_steps = 200000;
  double crossing_tolerance = 1e-3;
};

struct StaticReport {
  int substeps = 0;           // sub-steps that reached equilibrium
  int newton_iterations = 0;  // over all sub-steps
  int halvings = 0;           // sub-steps cut in two after a failed Newton
  int crossings = 0;          // instabilities crossed by damped dynamics
  std::uint64_t crossing_steps = 0;
  double force_ratio = 0.0;  // of the returned state
  double torque_ratio = 0.0;
};

// Deform `rev` quasi-statically to the deformation gradient `target` and leave it in equilibrium
// (velocities zero). Throws DemError, the REV unchanged, when no equilibrium is reached.
StaticReport deform_quasi_statically(Rev& rev, const Eigen::Matrix2d& target,
                                     const StaticOptions& options = {});

// Equilibrium at the present cell (a state taken from dynamics, a prepared REV).
StaticReport equilibrate(Rev& rev, const StaticOptions& options = {});

}  // namespace femdem::dem
