#include "femdem/dem/cell_control.hpp"

namespace femdem::dem {

CellControl CellControl::biaxial(double axial_compression_rate, double sigma2) {
  CellControl c;
  c.mode = {ControlMode::kStrainRate, ControlMode::kStress, ControlMode::kStress};
  c.strain_rate = {-axial_compression_rate, 0.0, 0.0};
  c.target_stress = {0.0, -sigma2, 0.0};
  // The lateral rate stays of the order of the axial one (dilatancy): allow a few times it.
  c.max_rate = 5.0 * std::abs(axial_compression_rate);
  return c;
}

CellControl CellControl::isotropic_stress(double pressure, double max_rate) {
  CellControl c;
  c.mode = {ControlMode::kStress, ControlMode::kStress, ControlMode::kStress};
  c.target_stress = {-pressure, -pressure, 0.0};
  c.max_rate = max_rate;
  return c;
}

CellControl CellControl::isotropic_strain(double compression_rate) {
  CellControl c;
  c.strain_rate = {-compression_rate, -compression_rate, 0.0};
  return c;
}

CellControl CellControl::simple_shear(double shear_rate, double sigma2) {
  CellControl c;
  // L = [[L11, 0], [shear_rate, 0]]: symmetric part D12 = shear_rate / 2, spin W12 = -D12.
  c.mode = {ControlMode::kStress, ControlMode::kStrainRate, ControlMode::kStrainRate};
  c.target_stress = {-sigma2, 0.0, 0.0};
  c.strain_rate = {0.0, 0.0, 0.5 * shear_rate};
  c.spin = -0.5 * shear_rate;
  c.max_rate = 5.0 * std::abs(shear_rate);
  return c;
}

}  // namespace femdem::dem
