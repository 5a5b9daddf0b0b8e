#pragma once
// The REV configuration a user writes in YAML. Every key is optional and defaults to the paper's
// value; unknown keys, wrong types and out-of-range values are errors naming file and key.
#include <cstdint>
#include <string>

namespace femdem::dem {

struct PreparationConfig {
  double initial_packing_fraction = 0.4;  // of the random gas before compaction
  double inertial_number = 1e-2;          // bound on the compaction strain rate
  double stress_tolerance = 2e-3;         // |sigma - target| / sigma2, each component
  double unbalanced_force_tolerance = 2e-3;
  double kinetic_tolerance = 1e-5;  // kinetic / elastic energy
  std::uint64_t max_steps = 4'000'000;
  double servo_periods = 0.3;  // stress servo time constant, in elastic wave periods
};

struct RevConfig {
  int n_grains = 400;
  std::uint64_t seed = 1;
  double kappa = 1000.0;  // kn / sigma2
  double p_star = 1.0;    // f_c / (a sigma2)
  double mu = 0.5;
  double kt_over_kn = 1.0;
  double d_min_over_d_max = 0.5;  // diameters uniform in [d_min, d_max], mean 1
  double damping_ratio = 0.7;     // normal viscous damping / critical damping of the pair
  double dt_fraction = 0.2;       // dt = dt_fraction sqrt(m_min / max(kn, 3 kt))
  double skin = 0.15;             // neighbour-list skin, in mean diameters
  PreparationConfig preparation;
};

// Load and validate; `path` appears in every error message.
RevConfig load_rev_config(const std::string& path);
// Parse from YAML text (the same validation; `origin` names the source in messages).
RevConfig parse_rev_config(const std::string& yaml_text, const std::string& origin);
// Throws DemError naming `origin` and the key when a value is out of range.
void validate(const RevConfig& config, const std::string& origin);
// The configuration back as YAML (stored with every REV file).
std::string to_yaml(const RevConfig& config);

}  // namespace femdem::dem
