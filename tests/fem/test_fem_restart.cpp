// A restart continues a run exactly: the solver state taken between two increments of a
// softening biaxial test (Drucker-Prager with cohesion softening, one weak element, step cuts),
// given to a fresh solver, gives the same increments, step sizes, iterations and numbers, bit for
// bit, as the uninterrupted run, for every Newton strategy (docs/restart.md).
#include <catch2/catch.hpp>

#include <iostream>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

struct Restartable {
  Mesh mesh = make_rectangle_mesh({0.05, 0.1, 2, 4, ElementType::Q8, {{0, 1}}});
  std::unique_ptr<StaticSolver> solver;
  Stage confine, compress;

  explicit Restartable(NewtonStrategy strategy) {
    DruckerPragerParameters p;
    p.young = 500;
    p.poisson = 0.3;
    p.cohesion = 0.5;
    p.friction_deg = 30;
    p.dilatancy_deg = 5;
    // (A fixed initial tangent does not converge past a softening peak: hardening there.)
    p.softening_modulus = strategy == NewtonStrategy::initial ? 2 : -2;
    p.residual_cohesion = 0.2;
    auto soil = with_strain_measure(make_drucker_prager(p), StrainMeasure::linear);
    p.cohesion = 0.4;
    auto weak = with_strain_measure(make_drucker_prager(p), StrainMeasure::linear);
    NewtonOptions options;
    options.strategy = strategy;
    // Few iterations allowed: the softening increments are cut and grown again, so the
    // step-size control has a history that a restart must carry.
    // (The initial tangent converges slowly past the peak: it gets more iterations.)
    options.max_iterations = strategy == NewtonStrategy::full       ? 5
                             : strategy == NewtonStrategy::modified ? 12
                                                                    : 40;
    options.easy_iterations = strategy == NewtonStrategy::full       ? 2
                              : strategy == NewtonStrategy::modified ? 6
                                                                     : 15;
    solver = std::make_unique<StaticSolver>(
        mesh, Kinematics::small,
        std::vector<MaterialAssignment>{{"domain", test::material(soil)},
                                        {"weak", test::material(weak)}},
        options);
    ImposedComponent hold{true, 0, 0}, none{};
    // (The initial tangent's increments converge linearly at best: a shorter path.)
    const double top_displacement = strategy == NewtonStrategy::initial ? -0.0025 : -0.006;
    confine.name = "confine";
    confine.increments = 2;
    confine.displacements = {{"bottom", {none, hold}}, {"corner", {hold, none}}};
    confine.pressures = {{"left", 0, 1}, {"right", 0, 1}, {"top", 0, 1}};
    compress.name = "compress";
    compress.increments = 12;
    compress.displacements = {{"bottom", {none, hold}},
                              {"corner", {hold, none}},
                              {"top", {none, ImposedComponent{true, top_displacement, 0}}}};
    compress.pressures = {{"left", 1, 1}, {"right", 1, 1}};
  }
};

// What the increments of a run were, exactly.
struct Record {
  std::vector<double> time, dt, force;
  std::vector<int> iterations, cuts;
  void add(const IncrementReport& r, const StaticSolver& s) {
    time.push_back(r.time);
    dt.push_back(r.dt);
    force.push_back(s.reaction("top")(1));
    iterations.push_back(r.iterations);
    cuts.push_back(r.cuts);
  }
};

struct Stop {};

}  // namespace

TEST_CASE("a restored solver state continues the run bit for bit", "[fem][restart]") {
  for (NewtonStrategy strategy :
       {NewtonStrategy::full, NewtonStrategy::modified, NewtonStrategy::initial}) {
    SECTION(to_string(strategy)) {
      // 1. The uninterrupted run.
      Restartable reference(strategy);
      Record whole;
      reference.solver->run_stage(reference.confine);
      reference.solver->run_stage(
          reference.compress, [&](const IncrementReport& r) { whole.add(r, *reference.solver); });
      int total_cuts = 0;
      for (int c : whole.cuts) total_cuts += c;
      std::cout << "restart (" << to_string(strategy) << "): " << whole.time.size()
                << " increments, " << total_cuts << " cuts\n";
      // The test means something only if the step size varied.
      REQUIRE(total_cuts > 0);

      // 2. Interrupted after each increment k in turn, restarted in a fresh solver.
      const int n = static_cast<int>(whole.time.size());
      for (int stop_after : {1, n / 2, n - 1}) {
        Restartable first(strategy);
        Record record;
        SolverState saved;
        first.solver->run_stage(first.confine);
        try {
          first.solver->run_stage(first.compress, [&](const IncrementReport& r) {
            record.add(r, *first.solver);
            if (static_cast<int>(record.time.size()) == stop_after) {
              saved = first.solver->state();
              throw Stop{};
            }
          });
        } catch (const Stop&) {
        }
        REQUIRE(saved.stage_name == "compress");
        Restartable second(strategy);
        second.solver->set_state(saved);
        second.solver->run_stage(second.compress,
                                 [&](const IncrementReport& r) { record.add(r, *second.solver); });
        CHECK(record.time == whole.time);
        CHECK(record.dt == whole.dt);
        CHECK(record.iterations == whole.iterations);
        CHECK(record.cuts == whole.cuts);
        CHECK(record.force == whole.force);
        CHECK(second.solver->displacement() == reference.solver->displacement());
        CHECK(second.solver->stresses() == reference.solver->stresses());
        CHECK(second.solver->output("equivalent_plastic_strain") ==
              reference.solver->output("equivalent_plastic_strain"));
        CHECK(second.solver->increments() == reference.solver->increments());
      }

      // 3. A state taken between stages starts the next stage from its beginning.
      Restartable between(strategy);
      between.solver->run_stage(between.confine);
      const SolverState after_confine = between.solver->state();
      CHECK(after_confine.stage_name.empty());
      Restartable resumed(strategy);
      resumed.solver->set_state(after_confine);
      resumed.solver->run_stage(resumed.compress);
      CHECK(resumed.solver->displacement() == reference.solver->displacement());
    }
  }
}

TEST_CASE("a solver state refuses a solver of another shape", "[fem][restart]") {
  Restartable small(NewtonStrategy::full);
  small.solver->run_stage(small.confine);
  SolverState s = small.solver->state();
  Mesh other = make_rectangle_mesh({0.05, 0.1, 2, 2, ElementType::Q8, {}});
  StaticSolver solver(other, Kinematics::small,
                      {{"domain", test::material(make_neo_hookean({1.0, 0.3}))}});
  CHECK_THROWS_WITH(solver.set_state(s), Catch::Contains("unknowns"));
  s.solution(0) = std::numeric_limits<double>::quiet_NaN();
  Restartable same(NewtonStrategy::full);
  CHECK_THROWS_WITH(same.solver->set_state(s), Catch::Contains("non-finite"));
  // A state taken inside a stage resumes only that stage.
  Restartable inside(NewtonStrategy::full);
  SolverState mid;
  try {
    inside.solver->run_stage(inside.confine, [&](const IncrementReport&) {
      mid = inside.solver->state();
      throw Stop{};
    });
  } catch (const Stop&) {
  }
  Restartable wrong(NewtonStrategy::full);
  wrong.solver->set_state(mid);
  CHECK_THROWS_WITH(wrong.solver->run_stage(wrong.compress), Catch::Contains("confine"));
}
