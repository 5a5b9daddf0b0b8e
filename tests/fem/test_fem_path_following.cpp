// Path following (Stage::path_following) against the analytical response of a bar with one
// linearly softening element: through a snap-back by indirect displacement control, through a
// limit point of a force-controlled bar by arc length; and the restart of a path-controlled
// stage, bit for bit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

constexpr double E = 100.0;      // Young's modulus of every element (nu = 0: a 1D problem)
constexpr double sigma_p = 1.0;  // strength of the weak element
constexpr double eps_p = sigma_p / E;

constexpr double residual_modulus = 1e-6 * E;  // of a broken cell (none would leave its mid-side
                                               // nodes free in y: a singular tangent)

// dP_iJ / dF_kL of P = E sym(F - I): E/2 (d_ik d_JL + d_iL d_Jk).
Mat4 elasticity() {
  Mat4 A = Mat4::Zero();
  for (int i = 0; i < 2; ++i)
    for (int J = 0; J < 2; ++J)
      for (int k = 0; k < 2; ++k)
        for (int L = 0; L < 2; ++L)
          A(pair_index(i, J), pair_index(k, L)) =
              0.5 * E * ((i == k && J == L) + (i == L && J == k));
  return A;
}

// Small strain, nu = 0, with linear softening of the yy component after eps_p (slope H < 0,
// down to zero stress at eps_f = eps_p - sigma_p / H, then residual_modulus x (eps - eps_f)) and
// secant unloading: a scalar damage driven by kappa, the largest eps_yy reached (the state). The
// other components stay elastic, so a column of elements in tension is exactly a bar in series.
class SofteningBarLaw final : public PointwiseLaw {
 public:
  explicit SofteningBarLaw(double H) : H_(H) {}
  std::string name() const override { return "softening_bar"; }
  std::size_t state_size() const override { return 1; }
  void initial_state(std::span<double> state) const override { state[0] = 0.0; }
  void evaluate(const Mat2& F, std::span<const double> state_in, Mat2& P, Mat4* A,
                std::span<double> state_out) const override {
    const Mat2 eps = 0.5 * (F + F.transpose()) - Mat2::Identity();
    const double e = eps(1, 1);
    const double kappa = std::max(state_in[0], e);
    state_out[0] = kappa;
    const double eps_f = eps_p - sigma_p / H_;
    auto envelope = [&](double k) {
      if (k <= eps_p) return E * k;
      return k >= eps_f ? residual_modulus * (k - eps_f) : sigma_p + H_ * (k - eps_p);
    };
    const bool loading = e >= state_in[0] && e > eps_p;
    const double secant = kappa <= eps_p ? E : envelope(kappa) / kappa;
    P = E * eps;  // xx and the shear (G = E / 2 with nu = 0)
    P(1, 1) = secant * e;
    if (!A) return;
    *A = elasticity();
    const int yy = pair_index(1, 1);
    (*A)(yy, yy) = loading ? (e >= eps_f ? residual_modulus : H_) : secant;
  }

 private:
  double H_;
};

// The bar's law outside the weak cell: elastic (a strength it never reaches).
class ElasticBarLaw final : public PointwiseLaw {
 public:
  std::string name() const override { return "elastic_bar"; }
  void evaluate(const Mat2& F, std::span<const double>, Mat2& P, Mat4* A,
                std::span<double>) const override {
    P = E * (0.5 * (F + F.transpose()) - Mat2::Identity());
    if (!A) return;
    *A = elasticity();
  }
};

std::unique_ptr<StaticSolver> bar_solver(const Mesh& mesh, double H, NewtonOptions options = {}) {
  return std::make_unique<StaticSolver>(
      mesh, Kinematics::small,
      std::vector<MaterialAssignment>{
          {"domain", test::material(std::make_shared<ElasticBarLaw>())},
          {"weak", test::material(std::make_shared<SofteningBarLaw>(H))}},
      options);
}

// A column of five unit Q8 cells, the middle one (row 2, group "weak") softening.
Mesh bar_mesh() {
  Mesh mesh = make_rectangle_mesh(RectangleSpec{1.0, 5.0, 1, 5, ElementType::Q8, {{0, 2}}});
  // Node groups on the weak cell's lower and upper edges: its elongation is the indirect control.
  for (double y : {2.0, 3.0}) {
    PhysicalGroup g;
    g.name = y == 2.0 ? "weak_bottom" : "weak_top";
    g.dim = 0;
    for (std::size_t n = 0; n < mesh.nodes.size(); ++n)
      if (std::abs(mesh.nodes[n].y() - y) < 1e-12) g.nodes.push_back(int(n));
    mesh.groups.push_back(g);
  }
  return mesh;
}

// Bottom on rollers, the lower-left corner held in x, the top pulled up.
Stage pulled_bar(double top_displacement, int increments) {
  Stage s;
  s.name = "pull";
  s.increments = increments;
  s.displacements.push_back({"bottom", {ImposedComponent{}, ImposedComponent{true, 0, 0}}});
  s.displacements.push_back({"corner", {ImposedComponent{true, 0, 0}, ImposedComponent{}}});
  s.displacements.push_back(
      {"top", {ImposedComponent{}, ImposedComponent{true, top_displacement, 0}}});
  return s;
}

// The analytical equilibrium path of the bar (length 5, the weak cell of length 1), as the
// distance of the point (u_top, sigma) from it: elastic u = 5 sigma / E while the weak cell has
// not peaked, else u = 4 sigma / E + eps_weak with eps_weak = eps_p + (sigma - sigma_p) / H
// on the softening branch (broken from eps_f on).
double distance_from_path(double u, double sigma, double eps_weak, double H) {
  const double eps_f = eps_p - sigma_p / H;
  if (eps_weak <= eps_p * (1 + 1e-9)) return std::abs(u - 5 * sigma / E);
  const double expected_sigma =
      eps_weak >= eps_f ? residual_modulus * (eps_weak - eps_f) : sigma_p + H * (eps_weak - eps_p);
  return std::abs(sigma - expected_sigma) / sigma_p + std::abs(u - (4 * sigma / E + eps_weak));
}

struct PathPoint {
  double tau, u_top, sigma, eps_weak;
  bool path_controlled;
};

PathPoint observe(const StaticSolver& solver, const IncrementReport& r) {
  PathPoint p;
  p.tau = solver.time();
  p.u_top = solver.mean_displacement("top").y();
  p.sigma = solver.reaction("top").y();  // width 1
  p.eps_weak =
      solver.mean_displacement("weak_top").y() - solver.mean_displacement("weak_bottom").y();
  p.path_controlled = r.path_controlled;
  return p;
}

// The bar pulled to u = 0.1 in 40 nominal increments, under indirect displacement control by
// the weak cell's elongation (upper minus lower edge).
Stage elongation_controlled_bar() {
  Stage stage = pulled_bar(0.1, 40);
  stage.path_following.control = PathControl::displacement;
  stage.path_following.terms = {{"weak_top", 1, 1.0}, {"weak_bottom", 1, -1.0}};
  return stage;
}

}  // namespace

TEST_CASE("indirect displacement control follows a bar through its snap-back",
          "[fem][path_following]") {
  // H = -50: steeper than E / (number of elastic cells) = 25, so after the peak the bar's end
  // moves back (u from 0.05 to 0.03 while sigma falls to 0): displacement control cannot
  // follow it, the weak cell's elongation grows all along.
  const double H = -50.0;
  const Mesh mesh = bar_mesh();
  const Stage stage = elongation_controlled_bar();
  auto solver = bar_solver(mesh, H);
  std::vector<PathPoint> path;
  solver->run_stage(stage, [&](const IncrementReport& r) { path.push_back(observe(*solver, r)); });

  REQUIRE(path.size() > 10);
  CHECK_FALSE(path.front().path_controlled);  // the first increment sets direction and dl
  double worst = 0.0, smallest_u_softening = 1e30;
  int on_snap_back = 0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const PathPoint& p = path[k];
    worst = std::max(worst, distance_from_path(p.u_top, p.sigma, p.eps_weak, H));
    if (p.eps_weak > eps_p * 1.001 && p.sigma > 0.05 && p.sigma < 0.95) {
      ++on_snap_back;
      smallest_u_softening = std::min(smallest_u_softening, p.u_top);
    }
    if (k > 0) CHECK(p.eps_weak > path[k - 1].eps_weak);  // the control grows
  }
  std::cout << "snap-back: " << path.size() << " increments, " << on_snap_back
            << " on the softening branch, smallest u there " << smallest_u_softening
            << ", largest distance from the analytical path " << worst << "\n";
  CHECK(worst < 1e-8);
  CHECK(on_snap_back >= 5);
  // The end moved back: u on the softening branch below the peak's u = 5 sigma_p / E = 0.05.
  CHECK(smallest_u_softening < 0.045);
  // The stage ends exactly at tau = 1 (u = 0.1), broken (sigma = 0).
  CHECK(path.back().tau == Approx(1.0).epsilon(1e-12));
  CHECK(path.back().u_top == Approx(0.1).epsilon(1e-10));
  CHECK(std::abs(path.back().sigma) < residual_modulus * 0.1);
  // Some increments moved tau backwards.
  int backwards = 0;
  for (std::size_t k = 1; k < path.size(); ++k)
    if (path[k].path_controlled && path[k].tau < path[k - 1].tau) ++backwards;
  CHECK(backwards >= 3);
}

TEST_CASE("displacement control cannot follow the snap-back: it jumps or gives up",
          "[fem][path_following]") {
  const double H = -50.0;
  const Mesh mesh = bar_mesh();
  auto solver = bar_solver(mesh, H);
  std::vector<PathPoint> path;
  bool gave_up = false;
  try {
    solver->run_stage(pulled_bar(0.1, 40),
                      [&](const IncrementReport& r) { path.push_back(observe(*solver, r)); });
  } catch (const DivergenceError&) {
    gave_up = true;
  }
  // No converged point inside the snap-back (0.05 < sigma < 0.95 on the softening branch).
  int on_snap_back = 0;
  for (const auto& p : path)
    if (p.eps_weak > eps_p * 1.001 && p.sigma > 0.05 && p.sigma < 0.95) ++on_snap_back;
  std::cout << "displacement control: " << path.size() << " increments, "
            << (gave_up ? "gave up" : "completed") << ", " << on_snap_back
            << " points on the snap-back\n";
  CHECK(on_snap_back == 0);
}

TEST_CASE("arc length follows a force-controlled bar through its limit point",
          "[fem][path_following]") {
  // H = -10 (no snap-back in displacement), but the bar is loaded by a traction on its top:
  // the load factor must fall after the peak, which force control cannot do.
  const double H = -10.0;
  const Mesh mesh = bar_mesh();
  Stage stage;
  stage.name = "force";
  stage.increments = 10;
  stage.displacements.push_back({"bottom", {ImposedComponent{}, ImposedComponent{true, 0, 0}}});
  stage.displacements.push_back({"corner", {ImposedComponent{true, 0, 0}, ImposedComponent{}}});
  stage.tractions.push_back({"top", Vec2::Zero(), Vec2(0.0, 1.25 * sigma_p)});
  stage.path_following.control = PathControl::arc_length;
  stage.path_following.max_increments = 40;
  auto solver = bar_solver(mesh, H);
  std::vector<PathPoint> path;
  try {
    solver->run_stage(stage, [&](const IncrementReport& r) {
      PathPoint p = observe(*solver, r);
      p.sigma = 1.25 * sigma_p * solver->time();  // the traction (the top is free)
      path.push_back(p);
    });
    FAIL("the traction never reaches 1.25 sigma_p: the stage must stop at max_increments");
  } catch (const DivergenceError& e) {
    FAIL(e.what());
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("max_increments") != std::string::npos);
  }
  REQUIRE(path.size() == 40);
  double worst = 0.0, peak = 0.0;
  for (const auto& p : path) {
    worst = std::max(worst, distance_from_path(p.u_top, p.sigma, p.eps_weak, H));
    peak = std::max(peak, p.sigma);
  }
  std::cout << "arc length: peak traction " << peak << ", last " << path.back().sigma
            << ", largest distance from the analytical path " << worst << "\n";
  CHECK(worst < 1e-8);
  CHECK(peak <= sigma_p * (1 + 1e-9));
  CHECK(peak > 0.9 * sigma_p);
  CHECK(path.back().sigma < 0.5 * sigma_p);  // well down the softening branch
}

TEST_CASE("a path-controlled stage restarts bit for bit", "[fem][path_following][restart]") {
  const double H = -50.0;
  const Mesh mesh = bar_mesh();
  const Stage stage = elongation_controlled_bar();
  auto reference = bar_solver(mesh, H);
  std::vector<SolverState> states;
  std::vector<double> times;
  reference->run_stage(stage, [&](const IncrementReport&) {
    states.push_back(reference->state());
    times.push_back(reference->time());
  });
  // Restart inside the snap-back (tau going down): the state must carry the control increment
  // and the predictor with its negative step.
  std::size_t k = 1;
  while (k + 1 < states.size() && !(times[k] < times[k - 1])) ++k;
  REQUIRE(k + 1 < states.size());
  CHECK(states[k].predictor_dt < 0);
  auto restarted = bar_solver(mesh, H);
  restarted->set_state(states[k]);
  std::vector<double> times_after;
  restarted->run_stage(stage,
                       [&](const IncrementReport&) { times_after.push_back(restarted->time()); });
  REQUIRE(times_after.size() == times.size() - k - 1);
  for (std::size_t j = 0; j < times_after.size(); ++j) CHECK(times_after[j] == times[k + 1 + j]);
  CHECK(restarted->solution() == reference->solution());
}

TEST_CASE("path following refuses what it cannot do, naming the key", "[fem][path_following]") {
  const Mesh mesh = bar_mesh();
  NewtonOptions initial;
  initial.strategy = NewtonStrategy::initial;
  Stage stage = pulled_bar(0.1, 10);
  stage.path_following.control = PathControl::displacement;
  stage.path_following.terms = {{"weak_top", 1, 1.0}};
  auto refused = [&](StaticSolver& s, const Stage& st, const std::string& words) {
    try {
      s.run_stage(st);
    } catch (const Error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find(words) != std::string::npos);
      return;
    }
    FAIL("not refused: " + words);
  };
  refused(*bar_solver(mesh, -50.0, initial), stage, "strategy full or modified");
  Stage no_terms = stage;
  no_terms.path_following.terms.clear();
  refused(*bar_solver(mesh, -50.0), no_terms, "needs at least one term");
  // A control that shrinks under the loading (the weights flipped).
  Stage flipped = stage;
  flipped.path_following.terms = {{"weak_top", 1, -1.0}};
  refused(*bar_solver(mesh, -50.0), flipped, "did not increase over the first increment");
  CHECK(path_control_from_string("arc_length") == PathControl::arc_length);
  CHECK_THROWS_AS(path_control_from_string("riks"), Error);
}
