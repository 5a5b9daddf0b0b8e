// Newton divergence: the increment is cut by cut_factor down to min_step_fraction of the nominal
// one, then run_stage throws DivergenceError with a diagnosis naming the failing Gauss points,
// the reason of every attempt and the nodes with the largest residual; the solver's state is
// still the last converged one and can be restarted from.
#include <catch2/catch.hpp>

#include <cmath>
#include <iostream>
#include <limits>
#include <numeric>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

// Linear elasticity that refuses a vertical compressive strain beyond `limit` (a stand-in for
// a material that cannot respond, like a REV asked for too large a step).
class BrittleLaw final : public PointwiseLaw {
 public:
  explicit BrittleLaw(double limit)
      : elastic_(with_strain_measure(make_linear_elastic({100.0, 0.3}), StrainMeasure::linear)),
        limit_(limit) {}
  std::string name() const override { return "brittle"; }
  std::size_t state_size() const override { return elastic_->state_size(); }
  void initial_state(std::span<double> state) const override { elastic_->initial_state(state); }
  void evaluate(const Mat2& F, std::span<const double> state_in, Mat2& P, Mat4* A,
                std::span<double> state_out) const override {
    const double compression = 1.0 - F(1, 1);
    if (compression > limit_)
      throw EvaluationFailure("brittle: vertical compression " + std::to_string(compression) +
                              " beyond the limit " + std::to_string(limit_));
    elastic_->evaluate(F, state_in, P, A, state_out);
  }

 private:
  std::shared_ptr<PointwiseLaw> elastic_;
  double limit_;
};

// Linear elasticity plus a deterministic "noise" in the stress, a function of the bits of F
// (amplitude `noise` x E): like a DEM REV, the response is not smooth below that level, and
// Newton wanders at the noise floor instead of converging to a tight tolerance.
class NoisyLaw final : public PointwiseLaw {
 public:
  explicit NoisyLaw(double noise)
      : elastic_(with_strain_measure(make_linear_elastic({100.0, 0.3}), StrainMeasure::linear)),
        noise_(noise) {}
  std::string name() const override { return "noisy"; }
  std::size_t state_size() const override { return elastic_->state_size(); }
  void initial_state(std::span<double> state) const override { elastic_->initial_state(state); }
  void evaluate(const Mat2& F, std::span<const double> state_in, Mat2& P, Mat4* A,
                std::span<double> state_out) const override {
    elastic_->evaluate(F, state_in, P, A, state_out);
    const double h = std::sin(1e6 * (F(0, 0) + 3 * F(1, 1) + 7 * F(0, 1))) * 43758.5453;
    P(1, 1) += noise_ * 100.0 * (h - std::floor(h) - 0.5);
  }

 private:
  std::shared_ptr<PointwiseLaw> elastic_;
  double noise_;
};

Stage vertical_compression(double total, int increments) {
  Stage s;
  s.name = "compress";
  s.increments = increments;
  s.displacements.push_back({"bottom", {ImposedComponent{}, ImposedComponent{true, 0, 0}}});
  s.displacements.push_back({"corner", {ImposedComponent{true, 0, 0}, ImposedComponent{}}});
  s.displacements.push_back({"top", {ImposedComponent{}, ImposedComponent{true, total, 0}}});
  return s;
}

}  // namespace

TEST_CASE(
    "a material failure cuts the step to min_step_fraction, then DivergenceError names "
    "the failing Gauss points",
    "[fem][divergence]") {
  // 2 x 1 Q4, the right cell (element 2) brittle: under the homogeneous compression
  // eps_yy = -0.1 tau it refuses beyond tau = 0.52; the left cell is plain elastic. (One row of
  // Q4: the first iterate of an increment, which moves only the top, is homogeneous too.)
  RectangleSpec spec{1.0, 1.0, 2, 1, ElementType::Q4, {{1, 0}}};
  const Mesh mesh = make_rectangle_mesh(spec);
  NewtonOptions opt;
  opt.cut_factor = 0.5;
  opt.min_step_fraction = 0.1;  // nominal dt 0.5: the minimum is 0.05
  StaticSolver solver(mesh, Kinematics::small,
                      {{"domain", test::material(with_strain_measure(
                                      make_linear_elastic({100.0, 0.3}), StrainMeasure::linear))},
                       {"weak", test::material(std::make_shared<BrittleLaw>(0.052))}},
                      opt);
  const Stage stage = vertical_compression(-0.1, 2);
  int converged = 0;
  Eigen::VectorXd u_converged;
  bool thrown = false;
  try {
    solver.run_stage(stage, [&](const IncrementReport&) {
      ++converged;
      u_converged = solver.displacement();
    });
  } catch (const DivergenceError& e) {
    thrown = true;
    const DivergenceDiagnosis& d = e.diagnosis();
    std::cout << "what(): " << e.what() << "\n\n" << format_diagnosis(d) << "\n";
    // The existing message's first words, for what matches on them.
    CHECK(std::string(e.what()).rfind("stage 'compress': no convergence at t = ", 0) == 0);
    CHECK(std::string(e.what()).find("min_step_fraction") != std::string::npos);
    // The first increment (dt = 0.5, eps = 0.05) converged; the second was cut 0.5 -> 0.25 ->
    // 0.125 -> 0.0625 (each failed: 0.5 + 0.0625 is still beyond tau = 0.52); the next,
    // 0.03125, is below the minimum 0.05.
    CHECK(d.stage == "compress");
    CHECK(d.converged_time == Approx(0.5));
    CHECK(d.converged_increments == 1);
    CHECK(d.nominal_dt == Approx(0.5));
    CHECK(d.min_dt == Approx(0.05));
    CHECK(d.next_dt == Approx(0.03125));
    REQUIRE(d.attempts.size() == 4);
    const double expected_dt[] = {0.5, 0.25, 0.125, 0.0625};
    for (std::size_t k = 0; k < 4; ++k) {
      CHECK(d.attempts[k].dt == Approx(expected_dt[k]));
      CHECK(d.attempts[k].reason == AttemptFailure::material_failure);
      CHECK(d.attempts[k].message.find("brittle: vertical compression") != std::string::npos);
      CHECK(d.attempts[k].flagged_points == solver.point_offsets()[2] - solver.point_offsets()[1]);
    }
    // Every Gauss point of element 2, and only those, with the law's message.
    const std::size_t per_element = solver.point_offsets()[1];
    REQUIRE(d.points.size() == per_element);
    for (std::size_t q = 0; q < d.points.size(); ++q) {
      const FlaggedPoint& p = d.points[q];
      CHECK(p.element_id == 2);
      CHECK(p.element == 1);
      CHECK(p.point == static_cast<int>(q));
      CHECK(p.global_point == solver.point_offsets()[1] + q);
      CHECK(p.material == "brittle");
      CHECK(p.note.find("beyond the limit 0.052") != std::string::npos);
      CHECK(p.position.x() > 0.5);  // in the right cell
      CHECK((p.position - solver.point_position(p.global_point)).norm() < 1e-14);
    }
    const std::string text = format_diagnosis(d);
    CHECK(text.find("element 2 point 0") != std::string::npos);
    CHECK(text.find("smaller load increments") != std::string::npos);
  }
  REQUIRE(thrown);
  // The state is the last converged one, and state() describes it.
  CHECK(converged == 1);
  CHECK(solver.time() == Approx(0.5));
  CHECK(solver.increments() == 1);
  CHECK((solver.displacement() - u_converged).norm() == 0.0);
  CHECK(solver.mean_displacement("top")(1) == Approx(-0.05));
  const SolverState state = solver.state();
  CHECK(state.time == Approx(0.5));
  CHECK(state.stage_name == "compress");
  CHECK(state.stage_time == Approx(0.5));
  CHECK((state.solution - u_converged).norm() == 0.0);
}

TEST_CASE(
    "max_iterations = 1: the attempts fail by the iteration limit; the diagnosis has the "
    "Newton history and the largest residuals; the state restarts",
    "[fem][divergence]") {
  const Mesh mesh = make_rectangle_mesh({1.0, 1.0, 3, 3, ElementType::Q8, {}});
  NewtonOptions opt;
  opt.max_iterations = 1;  // one correction cannot reach 1e-8 on this nonlinear problem
  opt.line_search = false;
  opt.cut_factor = 0.5;
  opt.min_step_fraction = 0.02;
  auto model = [] { return test::material(make_neo_hookean({100.0, 0.3})); };
  StaticSolver solver(mesh, Kinematics::large, {{"domain", model()}}, opt);
  Stage stage = vertical_compression(-0.3, 1);
  stage.displacements[2].component[0] = {true, 0.1, 0};  // and shear the top
  const Eigen::VectorXd u0 = solver.displacement();
  bool thrown = false;
  SolverState state;
  try {
    solver.run_stage(stage);
  } catch (const DivergenceError& e) {
    thrown = true;
    const DivergenceDiagnosis& d = e.diagnosis();
    std::cout << format_diagnosis(d) << "\n";
    // 1, 0.5, ..., 2^-5 = 0.03125 tried; 0.015625 < 0.02 was not. The first attempt, which
    // moves only the top row, inverts its elements: the law refuses (det F <= 0).
    REQUIRE(d.attempts.size() == 6);
    CHECK(d.attempts[0].dt == 1.0);
    CHECK(d.attempts[0].reason == AttemptFailure::material_failure);
    CHECK(d.attempts[0].message.find("neo_hookean: det F") != std::string::npos);
    CHECK(d.attempts[0].flagged_points > 0);
    for (std::size_t k = 1; k < d.attempts.size(); ++k) {
      CHECK(d.attempts[k].dt == Approx(std::pow(0.5, double(k))));
      CHECK(d.attempts[k].reason == AttemptFailure::max_iterations);
      CHECK(d.attempts[k].iterations == 1);
      CHECK(d.attempts[k].residual_ratio > opt.residual_tolerance);
      CHECK(d.attempts[k].flagged_points == 0);  // the material responded everywhere
      CHECK(d.attempts[k].dt == Approx(opt.cut_factor * d.attempts[k - 1].dt));
    }
    CHECK(d.attempts.back().dt >= d.min_dt);
    CHECK(d.next_dt < d.min_dt);
    CHECK(d.converged_time == 0.0);
    // The last attempt's iterations: the residual before and after the one correction.
    REQUIRE(d.last_history.size() == 2);
    CHECK(d.last_history[1].residual_norm / d.last_history[1].reference_force ==
          Approx(d.attempts.back().residual_ratio));
    CHECK(d.points.empty());
    // Five nodes, largest first, free (the top and bottom rows are prescribed in y, the top
    // also in x: their residual components there are 0).
    REQUIRE(d.largest_residuals.size() == 5);
    for (std::size_t k = 0; k < 5; ++k) {
      const ResidualNode& r = d.largest_residuals[k];
      CHECK(r.residual.norm() > 0.0);
      if (k > 0) CHECK(r.residual.norm() <= d.largest_residuals[k - 1].residual.norm());
      CHECK(r.node_id == mesh.node_ids[r.node]);
      CHECK((r.position - mesh.nodes[r.node]).norm() == 0.0);
      CHECK(r.position.y() < 1.0);  // not on the top, whose DOFs are all prescribed
    }
    CHECK(format_diagnosis(d).find("max_iterations") != std::string::npos);
    state = solver.state();
  }
  REQUIRE(thrown);
  CHECK(solver.time() == 0.0);
  CHECK((solver.displacement() - u0).norm() == 0.0);
  // The state taken after the throw restarts the stage in a solver allowed more iterations.
  NewtonOptions relaxed = opt;
  relaxed.max_iterations = 25;
  StaticSolver restarted(mesh, Kinematics::large, {{"domain", model()}}, relaxed);
  restarted.set_state(state);
  restarted.run_stage(stage);
  CHECK(restarted.time() == Approx(1.0));
  CHECK(restarted.mean_displacement("top")(1) == Approx(-0.3));
}

TEST_CASE("PointwiseMaterial notes every failing point of an evaluate and rethrows the first",
          "[fem][divergence]") {
  PointwiseMaterial material(std::make_shared<BrittleLaw>(0.01));
  material.initialize(3);
  std::vector<Mat2> F(3, Mat2::Identity()), P(3);
  F[0](1, 1) = 0.98;  // fails
  F[2](1, 1) = 0.97;  // fails
  REQUIRE_THROWS_WITH(material.evaluate(F, P, {}, TangentRequest::none),
                      Catch::Contains("compression 0.02"));
  const auto notes = material.trial_notes();
  REQUIRE(notes.size() == 2);
  CHECK(notes[0].point == 0);
  CHECK(notes[1].point == 2);
  CHECK(notes[1].note.find("compression 0.03") != std::string::npos);
  F[0] = F[2] = Mat2::Identity();
  material.evaluate(F, P, {}, TangentRequest::none);
  CHECK(material.trial_notes().empty());
}

TEST_CASE("the cycling policy stops an attempt that wanders at the noise floor",
          "[fem][divergence][cycling]") {
  // A tolerance far below the law's noise: without the policy every attempt runs to
  // max_iterations; with stall_iterations = 3 each stops after a few iterations without
  // decrease, reported as cycling, and the diagnosis says to loosen the tolerance.
  const Mesh mesh = make_rectangle_mesh({1.0, 1.0, 2, 2, ElementType::Q4, {}});
  auto run = [&](int stall_iterations) {
    NewtonOptions options;
    options.residual_tolerance = 1e-12;
    options.absolute_tolerance = 1e-14;
    options.max_iterations = 25;
    options.line_search = false;
    options.min_step_fraction = 0.2;
    options.stall_iterations = stall_iterations;
    StaticSolver solver(mesh, Kinematics::small,
                        {{"domain", test::material(std::make_shared<NoisyLaw>(1e-4))}}, options);
    try {
      solver.run_stage(vertical_compression(-0.01, 1));
    } catch (const DivergenceError& e) {
      return e.diagnosis();
    }
    FAIL("the noisy run converged to 1e-12");
    return DivergenceDiagnosis{};
  };
  const DivergenceDiagnosis off = run(0), on = run(3);
  int iterations_off = 0, iterations_on = 0;
  for (const auto& a : off.attempts) {
    CHECK(a.reason == AttemptFailure::max_iterations);
    iterations_off += a.iterations;
  }
  for (const auto& a : on.attempts) {
    CHECK(a.reason == AttemptFailure::cycling);
    // A few to reach the floor, then 3 without decrease: well before max_iterations.
    CHECK(a.iterations >= 3);
    CHECK(a.iterations <= 12);
    iterations_on += a.iterations;
  }
  std::cout << "cycling policy: " << on.attempts.size() << " attempts, " << iterations_on
            << " iterations (off: " << off.attempts.size() << " attempts, " << iterations_off
            << ")\n";
  CHECK(on.attempts.size() == off.attempts.size());  // the same cuts, far fewer iterations
  CHECK(iterations_on * 3 < iterations_off);
  CHECK_THAT(format_diagnosis(on), Catch::Contains("Newton cycled"));
}

TEST_CASE("the line-search floor: no halving at the noise floor, halving above it",
          "[fem][divergence][cycling]") {
  // The noisy law again, a tolerance below its noise and the cycling policy accepting at the
  // floor. Near the floor whether |R| falls is chance: a line search that insists on a decrease
  // halves the step again and again (each halving one more evaluation of every point) to take
  // a step of nothing. With line_search_floor above the noise floor no trial is halved; with a
  // floor below it the halvings are back (a level, not an off switch).
  const Mesh mesh = make_rectangle_mesh({1.0, 1.0, 2, 2, ElementType::Q4, {}});
  struct Outcome {
    int increments = 0, iterations = 0, halvings = 0, at_floor = 0;
    Eigen::VectorXd u;
  };
  auto run = [&](double floor) {
    NewtonOptions options;
    options.residual_tolerance = 1e-12;
    options.absolute_tolerance = 1e-14;
    options.max_iterations = 25;
    options.line_search = true;
    options.stall_iterations = 3;
    options.stall_accept = 2e-2;
    options.line_search_floor = floor;
    Outcome o;
    options.on_iteration = [&](const IterationReport& ir) {
      o.halvings += static_cast<int>(std::lround(std::log2(1.0 / ir.step)));
    };
    StaticSolver solver(mesh, Kinematics::small,
                        {{"domain", test::material(std::make_shared<NoisyLaw>(1e-4))}}, options);
    solver.run_stage(vertical_compression(-0.01, 4), [&](const IncrementReport& r) {
      ++o.increments;
      o.iterations += r.iterations;
      o.at_floor += r.accepted_at_floor ? 1 : 0;
    });
    o.u = solver.displacement();
    return o;
  };
  const Outcome insist = run(0.0), above = run(2e-2), below = run(1e-9);
  std::cout << "line-search floor: 0 -> " << insist.iterations << " iterations + "
            << insist.halvings << " halvings; 2e-2 -> " << above.iterations << " + "
            << above.halvings << "; 1e-9 -> " << below.iterations << " + " << below.halvings
            << "\n";
  for (const Outcome* o : {&insist, &above, &below}) {
    CHECK(o->increments == 4);
    CHECK(o->at_floor == 4);  // every increment ends at the noise floor
  }
  CHECK(insist.halvings > 0);
  CHECK(above.halvings == 0);
  CHECK(below.halvings > 0);
  // The same solution to the noise level (P noise 5e-3 of a stress of order 1).
  CHECK((above.u - insist.u).norm() <= 2e-2 * insist.u.norm());
}

TEST_CASE("stall_iterations_at_floor: a shorter window after an increment at the noise floor",
          "[fem][divergence][cycling]") {
  // The noisy law, a tolerance below its noise: every increment ends accepted at the floor.
  // With stall_iterations_at_floor = 2 the first increment still waits stall_iterations = 6
  // iterations without decrease (nothing says yet that the floor is there); every later one
  // stops 2 iterations after its best. The solution is the same to the noise level, and a
  // restart from state() carries the window (SolverState::last_accepted_at_floor).
  const Mesh mesh = make_rectangle_mesh({1.0, 1.0, 2, 2, ElementType::Q4, {}});
  NewtonOptions options;
  options.residual_tolerance = 1e-12;
  options.absolute_tolerance = 1e-14;
  options.max_iterations = 40;
  options.line_search = false;
  options.stall_iterations = 6;
  options.stall_accept = 2e-2;
  const Stage stage = vertical_compression(-0.01, 6);
  struct Run {
    std::vector<int> iterations, since_best;  // per increment
    int at_floor = 0;
    Eigen::VectorXd u;
    SolverState after_third;
  };
  // Iterations from the attempt's best |R| (the last one below stall_decrease x the best
  // before it) to its end: the window the cycling policy applied.
  auto since_best = [&](const IncrementReport& r) {
    double best = std::numeric_limits<double>::infinity();
    int since = 0;
    for (const IterationReport& ir : r.history) {
      if (ir.residual_norm < options.stall_decrease * best) {
        best = ir.residual_norm;
        since = 0;
      } else {
        ++since;
      }
    }
    return since;
  };
  auto run = [&](int at_floor_window, const SolverState* restart) {
    NewtonOptions o = options;
    o.stall_iterations_at_floor = at_floor_window;
    StaticSolver solver(mesh, Kinematics::small,
                        {{"domain", test::material(std::make_shared<NoisyLaw>(1e-4))}}, o);
    if (restart) solver.set_state(*restart);
    Run result;
    solver.run_stage(stage, [&](const IncrementReport& r) {
      result.iterations.push_back(r.iterations);
      result.since_best.push_back(since_best(r));
      result.at_floor += r.accepted_at_floor ? 1 : 0;
      if (r.increment == 3) result.after_third = solver.state();
    });
    result.u = solver.displacement();
    return result;
  };
  const Run wait = run(0, nullptr), quick = run(2, nullptr);
  auto sum = [](const std::vector<int>& v) { return std::accumulate(v.begin(), v.end(), 0); };
  std::cout << "stall_iterations_at_floor: 6 increments, " << sum(wait.iterations)
            << " iterations with the window 6 throughout, " << sum(quick.iterations)
            << " with 2 after the first at the floor\n";
  REQUIRE(wait.iterations.size() == 6);
  REQUIRE(quick.iterations.size() == 6);
  CHECK(wait.at_floor == 6);
  CHECK(quick.at_floor == 6);
  // The first increment: the same attempt, the full window.
  CHECK(quick.iterations[0] == wait.iterations[0]);
  CHECK(quick.since_best[0] == 6);
  for (std::size_t k = 0; k < 6; ++k) {
    CHECK(wait.since_best[k] == 6);
    if (k > 0) CHECK(quick.since_best[k] == 2);
  }
  CHECK(sum(quick.iterations) + 4 * 5 <= sum(wait.iterations));
  // The same solution to the noise level (P noise 5e-3 of a stress of order 1).
  CHECK((quick.u - wait.u).norm() <= 2e-2 * wait.u.norm());

  // Restart after the third increment: the rest is the uninterrupted run's, bit for bit. With
  // the flag cleared (a checkpoint from before it existed) the fourth increment waits 6 again.
  REQUIRE(quick.after_third.last_accepted_at_floor);
  const Run resumed = run(2, &quick.after_third);
  REQUIRE(resumed.iterations.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) CHECK(resumed.iterations[k] == quick.iterations[k + 3]);
  CHECK(resumed.u == quick.u);
  SolverState cleared = quick.after_third;
  cleared.last_accepted_at_floor = false;
  const Run from_cleared = run(2, &cleared);
  REQUIRE(from_cleared.since_best.size() == 3);
  CHECK(from_cleared.since_best[0] == 6);
  CHECK(from_cleared.since_best[1] == 2);
}

TEST_CASE("the advice names the line search when the first correction made |R| grow without it",
          "[fem][divergence]") {
  // divergence_advice is a function of the diagnosis alone: a last attempt whose |R| grew from
  // its first correction on.
  DivergenceDiagnosis d;
  d.stage = "s";
  d.residual_tolerance = 1e-2;
  FailedAttempt a;
  a.dt = 1e-6;
  a.reason = AttemptFailure::cycling;
  a.iterations = 4;
  a.residual_ratio = 0.85;
  d.attempts = {a};
  for (double r : {0.06, 0.23, 0.38, 0.95, 0.85}) {
    IterationReport ir;
    ir.iteration = static_cast<int>(d.last_history.size());
    ir.residual_norm = r;
    ir.reference_force = 1.0;
    d.last_history.push_back(ir);
  }
  auto mentions_line_search = [](const std::vector<std::string>& advice) {
    for (const auto& line : advice)
      if (line.find("line search is off") != std::string::npos) return true;
    return false;
  };
  d.line_search = false;
  const auto advice = divergence_advice(d);
  CHECK(mentions_line_search(advice));
  CHECK(advice.front().find("from 0.06 to 0.23") != std::string::npos);
  d.line_search = true;  // on already: nothing to say about it
  CHECK_FALSE(mentions_line_search(divergence_advice(d)));
  d.line_search = false;  // |R| fell at the first correction: not this symptom
  d.last_history[1].residual_norm = 0.03;
  CHECK_FALSE(mentions_line_search(divergence_advice(d)));
}
