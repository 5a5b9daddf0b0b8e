// Extreme cases of the stability suite that used to end silently and now stop with a diagnosis
// (issue 6): deep interpenetration, and the energy ledger at a scaled time step (dem-run).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../dem/test_helpers.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/load_path.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"

using namespace femdem::dem;

namespace {

// Two unit disks in a cell of side 8, overlapping by `overlap` (of the radius sum 1).
RevState pair_with_overlap(double overlap) {
  ContactMaterial m = testing::frictionless(0.0);
  return testing::hand_made(8.0, {0.5, 0.5}, {{2.0, 2.0}, {3.0 - overlap, 2.0}}, 1e-3, m);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("a step with an overlap beyond a quarter of the radius sum is refused with a diagnosis",
          "[stability][overlap]") {
  // Evaluating the forces of such a configuration is allowed (tests, tangent probes); moving it
  // is not.
  Rev deep(pair_with_overlap(0.3));
  CHECK_THROWS_WITH(deep.advance(CellControl{}, 1),
                    Catch::Contains("overlap reached 0.29") && Catch::Contains("raise kappa") &&
                        Catch::Contains("lower the imposed strain"));
  Rev shallow(pair_with_overlap(0.2));
  CHECK_NOTHROW(shallow.advance(CellControl{}, 1));
}

TEST_CASE("isotropic compression far past jamming stops instead of running on",
          "[stability][overlap]") {
  RevConfig config;
  config.n_grains = 40;
  Rev rev(prepare_rev(config, nullptr));
  PathOptions options;
  options.rate = 1e-2;
  options.final_strain = 0.3;  // it used to finish at p = 640 sigma2, overlaps of 0.4 radius sum
  options.output_every = 0.01;
  double reached = 0.0;
  try {
    run_path(rev, PathKind::kIsotropic, options, nullptr);
  } catch (const DemError& e) {
    reached = path_strain(rev, PathKind::kIsotropic);
    CHECK(std::string(e.what()).find("overlap") != std::string::npos);
  }
  CHECK(reached > 0.05);  // refused on the way, not at the start
  CHECK(reached < 0.3);
}

#if defined(DEM_PACK_EXE) && defined(DEM_RUN_EXE)
TEST_CASE("dem-run with a scaled time step restarts the ledger and reports the stress control",
          "[stability][tools]") {
  const std::string dir = STABILITY_TEST_DIR;
  {
    std::ofstream cfg(dir + "/ledger.yaml");
    cfg << "n_grains: 40\nseed: 2\n";
  }
  const std::string pack = std::string(DEM_PACK_EXE) + " --config " + dir + "/ledger.yaml --out " +
                           dir + "/ledger.h5 > /dev/null";
  REQUIRE(std::system(pack.c_str()) == 0);
  for (const char* scale : {"0.5", "1.5"}) {
    const std::string run = std::string(DEM_RUN_EXE) + " --rev " + dir +
                            "/ledger.h5 --strain 0.004 --output-every 0.001 --time-step-scale " +
                            scale + " --csv " + dir + "/ledger.csv > " + dir + "/ledger.out";
    REQUIRE(std::system(run.c_str()) == 0);
    std::ifstream csv(dir + "/ledger.csv");
    std::string header, line;
    std::getline(csv, header);
    // energy_balance_error is column 17 (docs/formats.md); it was -7e290 on the first line.
    int lines = 0;
    while (std::getline(csv, line)) {
      std::stringstream fields(line);
      std::string value;
      for (int c = 0; c < 17; ++c) std::getline(fields, value, ',');
      INFO("scale " << scale << ", line " << lines << ": " << line);
      CHECK(std::abs(std::stod(value)) < 1e-2);
      ++lines;
    }
    CHECK(lines == 5);
    CHECK(slurp(dir + "/ledger.out").find("stress_control_error=") != std::string::npos);
  }
}
#endif
