#pragma once
// How the periodic cell moves. Each symmetric component (11, 22, 12) of the velocity gradient is
// either imposed (strain control) or driven by the error of the same stress component (stress
// control); the spin is imposed. Full deformation-gradient control (h = F h0) is Rev::deform_to.
#include <Eigen/Dense>
#include <array>

namespace femdem::dem {

enum class ControlMode { kStrainRate, kStress };

struct CellControl {
  // Components in the order 11, 22, 12 (axis 1 vertical). Units: REV units, tension positive.
  std::array<ControlMode, 3> mode{ControlMode::kStrainRate, ControlMode::kStrainRate,
                                  ControlMode::kStrainRate};
  std::array<double, 3> strain_rate{0.0, 0.0, 0.0};    // imposed D_ij where mode is kStrainRate
  std::array<double, 3> target_stress{0.0, 0.0, 0.0};  // sigma_ij where mode is kStress
  double spin = 0.0;  // imposed W_12 = (L_12 - L_21) / 2; zero for the biaxial test
  // Bound on the magnitude of every stress-controlled rate, set from the inertial number.
  double max_rate = 1e-3;
  // Closed-loop time constant of the stress servo in units of the cell's elastic wave period.
  double servo_periods = 0.1;

  // Biaxial test: imposed axial strain rate (positive = compression, eps11 = 1 - F11 grows),
  // lateral stress -sigma2, zero shear stress with zero spin (L symmetric).
  static CellControl biaxial(double axial_compression_rate, double sigma2);
  // Isotropic stress control to -pressure on 11 and 22, zero shear stress.
  static CellControl isotropic_stress(double pressure, double max_rate);
  // Isotropic strain-rate compression (positive = compression).
  static CellControl isotropic_strain(double compression_rate);
  // Simple shear: L_21 = shear_rate (horizontal velocity grows with the vertical coordinate),
  // vertical stress -sigma2, L_22 = 0.
  static CellControl simple_shear(double shear_rate, double sigma2);
};

}  // namespace femdem::dem
