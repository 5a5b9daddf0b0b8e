// A REV law forced to fail: the solver cuts the step down to min_step_fraction and its
// DivergenceError lists the Gauss points with the REV's notes (RevMaterial::trial_notes()).
// A 60-grain REV on one Q8 keeps it to seconds.
#include <catch2/catch.hpp>

#include "couple_test_support.hpp"

#include <iostream>
#include <set>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

using namespace femdem;

namespace {

using couple::test::small_rev;

couple::RevLawOptions fast_options() {
  couple::RevLawOptions o;
  o.sigma2 = 100.0;
  o.inertial_number = 1e-2;
  o.max_relax_steps = 2000;
  o.tangent = couple::TangentKind::elastic;
  o.frame << 0, 1, 1, 0;
  o.threads = 1;
  return o;
}

// 0.3 % vertical compression of a 0.05 x 0.1 Q8 in one increment.
fem::Stage compression(const fem::RectangleSpec& spec) {
  fem::Stage stage;
  stage.name = "biaxial";
  stage.duration = 1.0;
  stage.increments = 1;
  fem::ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = -0.003 * spec.height;
  stage.displacements = {bottom, corner, top};
  return stage;
}

fem::RectangleSpec one_q8() {
  fem::RectangleSpec spec;
  spec.width = 0.05;
  spec.height = 0.1;
  return spec;
}

}  // namespace

TEST_CASE("REV law max_increment tiny: every cut fails, the diagnosis lists the refusing points",
          "[couple][divergence]") {
  couple::RevLawOptions o = fast_options();
  o.max_increment = 1e-6;  // any trial F of this loading is refused
  auto material = std::make_shared<couple::RevMaterial>(std::vector<dem::RevState>{small_rev()}, o);
  const fem::RectangleSpec spec = one_q8();
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions newton;
  newton.residual_tolerance = 1e-3;
  newton.min_step_fraction = 0.1;  // 1, 0.5, 0.25, 0.125 tried; 0.0625 is below
  fem::StaticSolver solver(mesh, fem::Kinematics::large, {{"domain", material}}, newton);
  bool thrown = false;
  try {
    solver.run_stage(compression(spec));
  } catch (const fem::DivergenceError& e) {
    thrown = true;
    const fem::DivergenceDiagnosis& d = e.diagnosis();
    std::cout << format_diagnosis(d) << "\n";
    REQUIRE(d.attempts.size() == 4);
    for (std::size_t k = 0; k < 4; ++k) {
      CHECK(d.attempts[k].dt == Approx(1.0 / double(1 << k)));
      CHECK(d.attempts[k].reason == fem::AttemptFailure::material_failure);
      CHECK(d.attempts[k].message.find("max_increment") != std::string::npos);
    }
    // The flagged points are exactly the REV's failing ones, each with its note.
    std::set<std::size_t> failing;
    for (std::size_t q = 0; q < material->trial_results().size(); ++q)
      if (!material->trial_results()[q].failure.empty()) failing.insert(q);
    REQUIRE(!failing.empty());
    REQUIRE(d.points.size() == failing.size());
    for (const fem::FlaggedPoint& p : d.points) {
      CHECK(failing.count(p.global_point) == 1);
      CHECK(p.element_id == 1);
      CHECK(p.material == "dem_rev");
      CHECK(p.note.find("REV failed: trial F too far") != std::string::npos);
    }
    CHECK(format_diagnosis(d).find("law max_increment") != std::string::npos);
  }
  REQUIRE(thrown);
  CHECK(solver.time() == 0.0);
  CHECK(solver.displacement().norm() == 0.0);
}

TEST_CASE("REV max_relax_steps tiny: the unsettled relaxations are noted at every point",
          "[couple][divergence]") {
  couple::RevLawOptions o = fast_options();
  o.max_relax_steps = 3;  // the REVs never settle
  auto material = std::make_shared<couple::RevMaterial>(std::vector<dem::RevState>{small_rev()}, o);
  const fem::RectangleSpec spec = one_q8();
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions newton;
  newton.residual_tolerance = 1e-12;  // out of reach of a DEM response in one iteration
  newton.max_iterations = 1;
  newton.line_search = false;
  newton.min_step_fraction = 0.2;  // 1, 0.5, 0.25 tried
  fem::StaticSolver solver(mesh, fem::Kinematics::large, {{"domain", material}}, newton);
  bool thrown = false;
  try {
    solver.run_stage(compression(spec));
  } catch (const fem::DivergenceError& e) {
    thrown = true;
    const fem::DivergenceDiagnosis& d = e.diagnosis();
    std::cout << format_diagnosis(d) << "\n";
    REQUIRE(d.attempts.size() == 3);
    for (const auto& a : d.attempts) CHECK(a.reason == fem::AttemptFailure::max_iterations);
    std::set<std::size_t> capped;
    for (std::size_t q = 0; q < material->trial_results().size(); ++q)
      if (material->trial_results()[q].relax_steps >= o.max_relax_steps) capped.insert(q);
    REQUIRE(!capped.empty());
    REQUIRE(d.points.size() == capped.size());
    for (const fem::FlaggedPoint& p : d.points) {
      CHECK(capped.count(p.global_point) == 1);
      CHECK(p.note.find("relaxation not settled: 3 steps, the cap max_relax_steps = 3") !=
            std::string::npos);
    }
    CHECK(d.attempts.back().flagged_points == capped.size());
    CHECK(format_diagnosis(d).find("law.relaxation.max_steps") != std::string::npos);
  }
  REQUIRE(thrown);
  CHECK(solver.time() == 0.0);
}
