// Pins the stress servo against its fast loop through the viscous contact forces (issue 6).
// Before the gain cap of Rev::servo_velocity_gradient, these REVs (small or soft, found by the
// stability suite) rattled under the biaxial path's lateral stress control: the damping dissipated
// 10-50 % more than the work done on the cell and the energy ledger broke by as much.
#include <catch2/catch.hpp>
#include <cmath>

#include "femdem/dem/load_path.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"

using namespace femdem::dem;

namespace {

struct Outcome {
  double energy_balance_error, damping_over_work, lateral_stress_error;
};

Outcome biaxial(const RevConfig& config, double strain, double servo_periods) {
  Rev rev(prepare_rev(config, nullptr));
  PathOptions options;
  options.rate = 1e-3;
  options.final_strain = strain;
  options.output_every = strain / 20;
  options.servo_periods = servo_periods;
  double lateral = 0.0;
  int samples = 0;
  run_path(rev, PathKind::kBiaxial, options, [&](const Rev& r) {
    lateral += std::abs(-r.contact_stress()(1, 1) - 1.0);
    ++samples;
  });
  const RevMeasures m = measure(rev);
  const EnergyLedger& e = rev.state().energy;
  return {m.energy_balance_error, e.damping_dissipated / e.work_on_cell, lateral / samples};
}

}  // namespace

TEST_CASE("the lateral stress servo does not rattle a soft 100-grain REV", "[stability][servo]") {
  RevConfig config;
  config.n_grains = 100;
  config.seed = 1;
  config.kappa = 300;
  config.p_star = 0;
  // The default servo (0.1 periods) and a faster one: both were unstable (ledger -0.21, -0.58).
  for (double periods : {0.1, 0.05}) {
    const Outcome o = biaxial(config, 0.003, periods);
    INFO("servo periods " << periods);
    CHECK(std::abs(o.energy_balance_error) < 5e-3);
    CHECK(o.damping_over_work < 0.05);  // it was 0.23 (0.1 periods) and 0.59 (0.05)
    CHECK(o.lateral_stress_error < 5e-3);
  }
}

TEST_CASE("a 20-grain REV keeps its energy balance under the biaxial path", "[stability][servo]") {
  RevConfig config;
  config.n_grains = 20;
  config.seed = 1;
  const Outcome o = biaxial(config, 0.02, 0.1);
  CHECK(std::abs(o.energy_balance_error) < 5e-3);  // it was -0.49
  CHECK(o.lateral_stress_error < 2e-2);
}
