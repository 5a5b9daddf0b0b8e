#pragma once
// What an REV reports: stress, fabric and the micro quantities of docs/dem.md.
//
// Definitions:
// * contacts: touching pairs (overlap > 0), cohesive or not;
// * coordination z = 2 Nc / N;
// * rattlers: grains with fewer than 2 contacts, removed iteratively (a grain whose only other
//   contacts are with rattlers is a rattler too); z_without_rattlers = 2 Nc' / (N - N_rattlers)
//   over the contacts between non-rattlers;
// * fabric tensor (1/Nc) sum n (x) n over contacts; orientation histogram of n over [0, pi);
// * cemented fraction: intact bonds / bonds at the reference state;
// * sliding fraction: contacts at the Coulomb limit / contacts.
#include <Eigen/Dense>
#include <vector>

#include "femdem/dem/rev.hpp"

namespace femdem::dem {

struct RevMeasures {
  Eigen::Matrix2d stress = Eigen::Matrix2d::Zero();          // Love-Weber, tension positive
  Eigen::Matrix2d kinetic_stress = Eigen::Matrix2d::Zero();  // -(1/S) sum m v (x) v
  Eigen::Matrix2d deformation_gradient = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d fabric = Eigen::Matrix2d::Zero();
  std::vector<int> orientation_histogram;
  std::size_t contacts = 0, rattlers = 0, cemented = 0, sliding = 0;
  double coordination = 0.0, coordination_without_rattlers = 0.0;
  double packing_fraction = 0.0;
  double pressure = 0.0;  // -(sigma11 + sigma22) / 2
  double cemented_fraction = 0.0, sliding_fraction = 0.0;
  double kinetic_energy = 0.0, potential_energy = 0.0, kinetic_ratio = 0.0;
  double unbalanced_force_ratio = 0.0;
  double energy_balance_error = 0.0;
  // Inertial number of the last step: |D| a sqrt(rho / p), with |D| the largest principal rate.
  double inertial_number = 0.0;
};

RevMeasures measure(const Rev& rev, int orientation_bins = 18);

}  // namespace femdem::dem
