#pragma once
// Sample preparation (docs/dem.md): random insertion in a loose cell, isotropic compaction to
// sigma2 = 1 with mu = 0 and no cohesion (dense state), then friction and cement switched on and
// the REV re-equilibrated at sigma2 under stress control. The relaxed state is the reference:
// h0, F = I, and the cemented contacts counted from it. Bitwise reproducible from the seed.
#include <cstdint>

#include "femdem/dem/rev_config.hpp"
#include "femdem/dem/rev_state.hpp"

namespace femdem::dem {

struct PreparationReport {
  std::uint64_t compaction_steps = 0;
  std::uint64_t equilibration_steps = 0;
  std::uint64_t bonds_at_switch_on = 0;
  std::uint64_t bonds_broken_in_equilibration = 0;
  std::uint64_t bonds_at_reference = 0;
  double packing_fraction = 0.0;
  double coordination = 0.0;
  double coordination_without_rattlers = 0.0;
  double pressure = 0.0;
  double stress_error = 0.0;  // max |sigma_ij + delta_ij| at the reference
  double wall_seconds = 0.0;
};

// The contact parameters and time step a configuration implies (REV units, sigma2 = 1).
ContactMaterial contact_material(const RevConfig& config);
double stable_time_step(const RevConfig& config);

RevState prepare_rev(const RevConfig& config, PreparationReport* report = nullptr);

}  // namespace femdem::dem
