// A one-dimensional softening layer with the second-gradient element, against the analytical
// solution of the rate problem (docs/second-gradient.md, "1D shear layer"). Simple shear
// u_y(x) of a bar [0, 1] x [0, 0.01]: with gamma = du_y/dx, tau - D gamma'' = T (constant);
// in the loading zone tau' = h gamma' (h = G H / (G + H) < 0), outside tau' = G gamma'
// (primes on tau, gamma, T: rates). With gamma' and d gamma'/dx continuous and the plastic rate
// vanishing at the zone boundary, the zone is |x - x0| < l / 2 with
//   l = 2 (pi - atan(sqrt(|h| / G))) sqrt(D / |h|),
// and the plastic-strain rate there is proportional to cos(k (x - x0)) - cos(k l / 2),
// k = sqrt(|h| / D).
#include <catch2/catch.hpp>

#include <cmath>

#include "femdem/couple/second_gradient.hpp"
#include "femdem/fem/laws.hpp"
#include "femdem/fem/solver.hpp"

using namespace femdem;

namespace {

constexpr double kYoung = 1000;

struct BarResult {
  double zone_width = 0;     // distance between the outermost Gauss points still loading
  double second_moment = 0;  // sqrt(12 <(x - x0)^2>) of the plastic-strain increment profile
  double element = 0;
  double peak_force = 0, final_force = 0;
  double min_cohesion = 0;  // the softening stays linear: no point at the residual cohesion
};

// Bar [0, 1] x [0, 0.01], nx Q8 elements, u_x = 0 everywhere (simple shear u_y(x)), von Mises
// (friction 0, tau = sqrt(J2) = c(k), k = plastic shear strain) with linear cohesion softening
// H, E = kYoung = 1000, nu = 0 (G = 500). The 2 weak_half central elements have `weak` times the
// cohesion, to place the zone (a weaker or narrower imperfection lets the homogeneous
// solution go on past the peak). The right end is moved up to `pre` gamma_y; the increment
// of plastic strain over the next `post` gamma_y is the measured profile.
BarResult run_bar(double D, double H, int nx, int weak_half = 2, double weak = 0.95,
                  double pre = 1.3, double post = 0.2) {
  const double E = kYoung, c0 = 1;
  fem::RectangleSpec spec;
  spec.width = 1;
  spec.height = 0.01;
  spec.nx = nx;
  spec.ny = 1;
  for (int i = nx / 2 - weak_half; i < nx / 2 + weak_half; ++i) spec.weak_cells.push_back({i, 0});
  const auto mesh = fem::make_rectangle_mesh(spec);
  auto law = [&](double c) {
    fem::DruckerPragerParameters p;
    p.young = E;
    p.poisson = 0;
    p.cohesion = c;
    p.friction_deg = 0;
    p.dilatancy_deg = 0;
    p.softening_modulus = H;
    p.residual_cohesion = 0;
    return std::make_shared<fem::PointwiseMaterial>(
        fem::with_strain_measure(fem::make_drucker_prager(p), fem::StrainMeasure::linear));
  };
  fem::NewtonOptions opt;
  opt.residual_tolerance = 1e-10;
  opt.max_iterations = 30;
  fem::StaticSolver s(
      mesh, fem::Kinematics::small, {{"domain", law(c0)}, {"weak", law(weak * c0)}}, opt,
      std::make_shared<couple::SecondGradientFormulation>(couple::SecondGradientParameters{D}));
  // Simple shear u_y(x): yield at tau = sqrt(J2) = c0, gamma_y = c0 / G.
  const double eps_y = c0 / (E / 2);
  fem::Stage st;
  st.name = "shear";
  st.displacements.push_back({"left", {fem::ImposedComponent{}, {true, 0, 0}}});
  st.displacements.push_back({"domain", {fem::ImposedComponent{true, 0, 0}, {}}});
  st.displacements.push_back({"weak", {fem::ImposedComponent{true, 0, 0}, {}}});
  BarResult r;
  r.element = 1.0 / nx;
  std::vector<double> k_before;
  auto force = [&] { return s.reaction("right")(1) / spec.height; };
  // To 1.2 eps_y over 24 increments, then record the plastic strain, then 4 more increments.
  st.displacements.push_back({"right", {fem::ImposedComponent{}, {true, pre * eps_y, 0}}});
  st.increments = 26;
  s.run_stage(st,
              [&](const fem::IncrementReport&) { r.peak_force = std::max(r.peak_force, force()); });
  k_before = s.output("equivalent_plastic_strain");
  st.displacements.back().component[1].total = post * eps_y;
  st.increments = 4;
  s.run_stage(st);
  r.final_force = force();
  r.min_cohesion = 1e300;
  for (double c : s.output("cohesion")) r.min_cohesion = std::min(r.min_cohesion, c);
  const auto k_after = s.output("equivalent_plastic_strain");
  std::vector<double> x, dk;
  double dk_max = 0;
  for (std::size_t p = 0; p < k_after.size(); ++p) {
    x.push_back(s.point_position(p)(0) - 0.5);
    dk.push_back(k_after[p] - k_before[p]);
    dk_max = std::max(dk_max, dk.back());
  }
  double lo = 0, hi = 0, w = 0, m2 = 0;
  for (std::size_t p = 0; p < x.size(); ++p) {
    if (dk[p] > 1e-3 * dk_max) {
      lo = std::min(lo, x[p]);
      hi = std::max(hi, x[p]);
    }
    w += dk[p];
    m2 += dk[p] * x[p] * x[p];
  }
  r.zone_width = hi - lo;
  r.second_moment = std::sqrt(12 * m2 / w);
  return r;
}

double softening_tangent(double E, double H) {
  // d tau / d gamma in simple shear for von Mises with dc/dk = H: tau = c(k), k = gamma_p,
  // so h = G H / (G + H), G = E / 2 (nu = 0).
  const double G = E / 2;
  return G * H / (G + H);
}

// Width of the loading zone; `modulus` is the elastic modulus of the 1D problem (G here).
double analytical_width(double E, double h, double D) {
  const double modulus = E / 2;
  return 2 * (M_PI - std::atan(std::sqrt(std::abs(h) / modulus))) * std::sqrt(D / std::abs(h));
}

// sqrt(12 <x^2>) of cos(k x) - cos(k l / 2) on |x| < l / 2, by the midpoint rule.
double analytical_second_moment(double E, double h, double D) {
  const double l = analytical_width(E, h, D), k = std::sqrt(std::abs(h) / D);
  double w = 0, m2 = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const double x = -l / 2 + (i + 0.5) * l / n;
    const double p = std::cos(k * x) - std::cos(k * l / 2);
    w += p;
    m2 += p * x * x;
  }
  return std::sqrt(12 * m2 / w);
}

}  // namespace

TEST_CASE("second gradient: the localized zone of a softening layer has the analytical width",
          "[bar]") {
  const double E = kYoung;
  struct Case {
    double D, H;
  };
  // h = -55.6 (H = -50) with D = 0.1 and 0.4 (the width doubles), h = -37.6 (H = -35) with
  // D = 0.1 (24 % wider). Steeper softening or a narrower zone makes the layer snap back under
  // an imposed end displacement (l / |h| < L / G roughly). Near the bifurcation Newton can
  // cycle between loading and unloading of the Gauss points at the zone ends: H = -25 does so
  // (docs/second-gradient.md), which is why it is not in this list.
  std::vector<double> moments;
  for (const Case c : {Case{0.1, -50}, Case{0.4, -50}, Case{0.1, -35}}) {
    const double h = softening_tangent(E, c.H);
    REQUIRE(h < 0);
    const auto r = run_bar(c.D, c.H, 100);
    const double l = analytical_width(E, h, c.D);
    const double m = analytical_second_moment(E, h, c.D);
    moments.push_back(r.second_moment);
    INFO("D = " << c.D << ", H = " << c.H << ", h = " << h << ": zone " << r.zone_width
                << " (analytical " << l << "), sqrt(12<x^2>) " << r.second_moment << " (analytical "
                << m << "), peak " << r.peak_force << ", final " << r.final_force
                << ", min cohesion " << r.min_cohesion);
    CHECK(r.min_cohesion > 0.1);                 // still on the linear softening branch
    CHECK(r.final_force < 0.95 * r.peak_force);  // the layer does soften
    // The outermost loading Gauss points: inside the zone, less than 3 elements from its ends
    // (the rate vanishes at the ends, so the last points fall below the 1e-3 threshold).
    CHECK(r.zone_width < l + r.element);
    CHECK(r.zone_width > l - 3 * r.element);
    // The profile: its second moment within 3 % of the analytical one.
    CHECK(r.second_moment == Approx(m).epsilon(0.03));
  }
  // D x 4: width x 2.
  CHECK(moments[1] / moments[0] == Approx(2.0).epsilon(0.03));
}
