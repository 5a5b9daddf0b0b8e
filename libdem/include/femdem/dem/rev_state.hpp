#pragma once
// The complete state of one periodic REV: everything that influences its future, and nothing else.
// Copying a RevState is the cheap in-memory clone the coupling uses at every Newton iteration;
// saving it to HDF5 and loading it back gives the same future bit for bit.
#include <Eigen/Dense>
#include <cstdint>
#include <vector>

namespace femdem::dem {

// Contact parameters in REV units (grain diameter a = 1, 2D density 1, sigma2 = 1).
struct ContactMaterial {
  double normal_stiffness = 1000.0;      // kn = kappa * sigma2
  double tangential_stiffness = 1000.0;  // kt = kn * kt_over_kn
  double friction = 0.5;                 // mu, Coulomb |f_t| <= mu f_el
  double cohesion_force = 1.0;           // f_c = p* a sigma2, acts only at cemented contacts
  double damping_ratio = 0.7;            // normal viscous damping, fraction of the pair's critical
};

// Per-pair flag bits, one byte per neighbour pair.
enum PairFlag : std::uint8_t {
  kTouching = 1,  // overlap > 0 at the last force evaluation
  kCemented = 2,  // intact cement bond (lost for good on sliding or opening)
  kSliding = 4,   // the Coulomb limit was reached at the last force evaluation
};

// Running energy bookkeeping (REV units), integrated step by step since the reference state.
struct EnergyLedger {
  double work_on_cell = 0.0;         // integral of S sigma : L dt
  double friction_dissipated = 0.0;  // sum of (f_t,trial^2 - f_t^2) / (2 kt) over sliding steps
  double damping_dissipated = 0.0;   // sum of c v_n^2 dt
  double breakage_released = 0.0;    // jump of the cohesion potential -f_c delta at bond breakage
  double initial_kinetic = 0.0;      // kinetic + potential energy at the ledger's origin
  double initial_potential = 0.0;
};

// Integral terms of the stress controller, part of the state so that a restart continues exactly.
struct ControllerMemory {
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();  // components 11, 22, 12
};

struct RevState {
  // Grains, structure of arrays. Mass m = pi r^2 (2D density 1), inertia m r^2 / 2: derived.
  std::vector<double> radius;
  std::vector<double> sx, sy;  // reduced coordinates in [0,1)^2; x = h s
  std::vector<double> vx, vy;  // velocity fluctuation about the affine field L x
  std::vector<double> omega;   // angular velocity (counter-clockwise positive)

  // Cell. h = F h_reference remap: the columns of h are the cell vectors; remap is the accumulated
  // unimodular integer matrix of lattice reductions, so F = h remap^-1 h_reference^-1.
  Eigen::Matrix2d h = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d h_reference = Eigen::Matrix2d::Identity();
  Eigen::Matrix2i remap = Eigen::Matrix2i::Identity();
  Eigen::Matrix2d velocity_gradient = Eigen::Matrix2d::Zero();  // L of the last step

  // Half neighbour list, sorted by (first, second) with first < second, and its contact history.
  // Pairs within r_i + r_j + skin at the last build; non-touching pairs carry zero history.
  std::vector<std::uint32_t> pair_first, pair_second;
  std::vector<double> tangential_force;  // f_t along t = e3 x n, acting on `second`
  std::vector<std::uint8_t> pair_flags;  // PairFlag bits
  // Where the grains and the cell were when the list was built (for the rebuild test).
  std::vector<double> build_sx, build_sy;
  Eigen::Matrix2d build_h = Eigen::Matrix2d::Identity();

  ContactMaterial material;
  double time_step = 0.0;
  double skin = 0.15;
  double time = 0.0;
  std::uint64_t steps = 0;
  std::uint64_t list_builds = 0;
  std::uint64_t remaps = 0;

  // Cement bookkeeping relative to the reference state.
  std::uint64_t cemented_at_reference = 0;
  std::uint64_t broken_by_sliding = 0;
  std::uint64_t broken_by_opening = 0;

  // The energy ledger costs ~10 % of a step; Gauss-point REVs of the coupling switch it off.
  bool track_energy = true;
  EnergyLedger energy;
  ControllerMemory controller;

  std::size_t size() const { return radius.size(); }
  // Bytes held by the state's arrays (the memory target is per REV).
  std::size_t memory_bytes() const;
};

// Derived grain properties, one place for the 2D density convention.
inline double grain_mass(double radius) {
  return 3.14159265358979323846 * radius * radius;
}
inline double grain_inertia(double radius) {
  return 0.5 * grain_mass(radius) * radius * radius;
}

// The deformation gradient of the cell relative to the reference state.
Eigen::Matrix2d deformation_gradient(const RevState& state);

// What a rotation of an REV does to its reference cell.
enum class RotationReference {
  kRotate,  // a change of observer: the reference turns too, F -> R F R^T
  kKeep,    // a superposed rigid rotation of the deformation: F -> R F
};
// The same REV with every cell vector, grain velocity and the last L rotated by R (x -> R x);
// reduced coordinates and the scalar contact history are frame-free and stay as they are.
RevState rotated(const RevState& state, const Eigen::Matrix2d& R, RotationReference reference);

}  // namespace femdem::dem
