// Scene YAML validation: unknown keys, wrong types and out-of-range values are refused with
// messages naming the file and the key; a valid scene runs.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "femdem/fem/scene.hpp"

using namespace femdem::fem;
using Catch::Matchers::Contains;

namespace {

const char* kValid = R"(mesh:
  rectangle: {width: 1, height: 1, nx: 2, ny: 2, element: Q4}
kinematics: small
materials:
  domain: {law: linear_elastic, young: 100, poisson: 0.25}
stages:
  - increments: 1
    displacements:
      - {group: bottom, uy: 0}
      - {group: corner, ux: 0}
      - {group: top, uy: -0.01}
)";

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto dir = std::filesystem::temp_directory_path() / "femdem_fem_scene";
  std::filesystem::create_directories(dir);
  const auto file = dir / name;
  std::ofstream(file) << text;
  return file;
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto i = s.find(from);
  REQUIRE(i != std::string::npos);
  return s.replace(i, from.size(), to);
}

}  // namespace

TEST_CASE("a valid scene loads and runs", "[fem][scene]") {
  const Scene scene = load_scene(write("valid.yaml", kValid));
  const Mesh mesh = scene.build_mesh();
  StaticSolver solver(mesh, scene.kinematics, scene.make_materials(), scene.newton);
  for (const auto& s : scene.stages) solver.run_stage(s);
  // Uniaxial strain -0.01 with free sides (plane strain): sigma_yy = -E/(1 - nu^2) * 0.01.
  CHECK(solver.reaction("top")(1) == Approx(-100 / (1 - 0.0625) * 0.01).epsilon(1e-10));
  CHECK(scene.loaded_groups() == std::vector<std::string>{"bottom", "corner", "top"});
}

TEST_CASE("scene errors name the file, the key and the expected form", "[fem][scene]") {
  struct Case {
    std::string name, from, to;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"unknown_top.yaml", "kinematics: small", "kinematic: small", {"unknown key 'kinematic'"}},
      {"unknown_law_key.yaml",
       "young: 100",
       "young: 100, youngs: 1",
       {"unknown key 'materials.domain.youngs'"}},
      {"wrong_type.yaml",
       "young: 100",
       "young: abc",
       {"'materials.domain.young'", "expected a number > 0", "got 'abc'"}},
      {"out_of_range.yaml",
       "poisson: 0.25",
       "poisson: 0.7",
       {"'materials.domain.poisson'", "(-1, 0.5)"}},
      {"bad_increments.yaml",
       "increments: 1",
       "increments: 0",
       {"'stages[0].increments'", "integer >= 1"}},
      {"bad_enum.yaml",
       "kinematics: small",
       "kinematics: tiny",
       {"'kinematics'", "small large", "got 'tiny'"}},
      {"bad_component.yaml", "uy: -0.01", "uy: [1, 2]", {"'stages[0].displacements[2].uy'"}},
      {"unknown_stage_key.yaml",
       "increments: 1",
       "increments: 1\n    increment: 2",
       {"'stages[0].increment'"}},
      {"dp_key_on_elastic.yaml",
       "young: 100",
       "young: 100, cohesion: 1",
       {"materials.domain.cohesion"}},
  };
  for (const auto& c : cases) {
    const auto file = write(c.name, replace(kValid, c.from, c.to));
    INFO(c.name);
    try {
      load_scene(file);
      FAIL("no error for " << c.name);
    } catch (const Error& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.find(file.string()) != std::string::npos);
      for (const auto& x : c.expect) CHECK(msg.find(x) != std::string::npos);
    }
  }
}

TEST_CASE("a scene naming a group the mesh lacks is refused naming both", "[fem][scene]") {
  const auto file = write("missing_group.yaml", replace(kValid, "group: top", "group: lid"));
  const Scene scene = load_scene(file);
  CHECK_THROWS_WITH(scene.build_mesh(), Contains("'lid'") && Contains(file.string()));
  const auto missing =
      write("missing_mesh.yaml",
            replace(kValid, "rectangle: {width: 1, height: 1, nx: 2, ny: 2, element: Q4}",
                    "file: nowhere.msh"));
  CHECK_THROWS_WITH(load_scene(missing).build_mesh(), Contains("nowhere.msh"));
}
