// Reproducibility: HDF5 round trip, clones, seeds.
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>

#include "femdem/dem/error.hpp"
#include "femdem/dem/load_path.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"
#include "femdem/dem/rev_io.hpp"
#include "test_helpers.hpp"

using namespace femdem::dem;
using femdem::dem::testing::require_identical;

namespace {

RevState loaded_rev() {
  RevConfig config;
  config.n_grains = 80;
  config.seed = 5;
  Rev rev(prepare_rev(config));
  PathOptions options;
  options.final_strain = 0.01;
  run_path(rev, PathKind::kBiaxial, options, nullptr);
  return rev.state();
}

}  // namespace

TEST_CASE("HDF5 round trip is exact and continues bit for bit", "[io]") {
  const RevState state = loaded_rev();
  const std::string path = "dem_state_io_roundtrip.h5";
  save_rev(path, state, "n_grains: 80\n");
  std::string config;
  const RevState back = load_rev(path, &config);
  require_identical(state, back);
  CHECK(config == "n_grains: 80\n");
  Rev a(state), b(back);
  const CellControl control = CellControl::biaxial(1e-3, 1.0);
  a.advance(control, 3000);
  b.advance(control, 3000);
  require_identical(a.state(), b.state());
  REQUIRE(a.contact_stress() == b.contact_stress());
  std::remove(path.c_str());
}

TEST_CASE("restoring a cloned state repeats the same steps exactly", "[io][clone]") {
  Rev rev(loaded_rev());
  const RevState saved = rev.state();
  const CellControl control = CellControl::biaxial(1e-3, 1.0);
  rev.advance(control, 2500);
  const RevState first = rev.state();
  const Eigen::Matrix2d first_stress = rev.contact_stress();
  rev.set_state(saved);
  rev.advance(control, 2500);
  require_identical(first, rev.state());
  REQUIRE(first_stress == rev.contact_stress());
  CHECK(saved.memory_bytes() < 64 * 1024 * 80 / 400 + 4096);
}

TEST_CASE("same seed, same REV; another seed, another REV", "[io][seed]") {
  RevConfig config;
  config.n_grains = 60;
  config.seed = 42;
  const RevState a = prepare_rev(config), b = prepare_rev(config);
  require_identical(a, b);
  config.seed = 43;
  const RevState c = prepare_rev(config);
  CHECK(a.sx != c.sx);
}

TEST_CASE("bad REV files are refused with the file and the item named", "[io][refusal]") {
  const std::string path = "dem_state_io_bad.h5";
  {
    std::ofstream out(path);
    out << "not an hdf5 file";
  }
  CHECK_THROWS_WITH(load_rev(path), Catch::Contains(path) && Catch::Contains("not an HDF5 file"));
  CHECK_THROWS_WITH(load_rev("does-not-exist.h5"), Catch::Contains("does-not-exist.h5"));
  // A truncated copy of a real file.
  const RevState state = loaded_rev();
  save_rev(path, state);
  std::ifstream in(path, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  CHECK_THROWS_AS(load_rev(path), DemError);
  std::remove(path.c_str());
}

TEST_CASE("results do not depend on the neighbour-list skin (when the list is rebuilt)",
          "[io][neighbours]") {
  // Forces add up in sorted pair order and pairs out of contact add nothing, so the skin only
  // changes how often the list is rebuilt, never a bit of the result.
  RevConfig config;
  config.n_grains = 60;
  config.seed = 9;
  config.skin = 0.1;
  Rev thin(prepare_rev(config));
  config.skin = 0.4;
  Rev thick(prepare_rev(config));
  REQUIRE(thin.state().sx == thick.state().sx);
  REQUIRE(thin.state().vx == thick.state().vx);
  REQUIRE(thin.state().h == thick.state().h);
  const CellControl control = CellControl::biaxial(1e-3, 1.0);
  thin.advance(control, 3000);
  thick.advance(control, 3000);
  CHECK(thin.state().list_builds > thick.state().list_builds);
  REQUIRE(thin.state().sx == thick.state().sx);
  REQUIRE(thin.state().omega == thick.state().omega);
  REQUIRE(thin.contact_stress() == thick.contact_stress());
}
