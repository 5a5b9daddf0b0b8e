// Every law's tangent equals central finite differences of its stress.
#include <catch2/catch.hpp>

#include <iostream>

#include "fem_test_support.hpp"

using namespace femdem::fem;

namespace {

// Largest |A - A_fd| relative to |A|, at F from state_in.
double tangent_error(const PointwiseLaw& law, const Mat2& F, const std::vector<double>& state) {
  std::vector<double> out(law.state_size());
  Mat2 P;
  Mat4 A;
  law.evaluate(F, state, P, &A, out);
  Mat4 Afd;
  const double h = 1e-6;
  for (int k = 0; k < 2; ++k)
    for (int L = 0; L < 2; ++L) {
      Mat2 Fp = F, Fm = F, Pp, Pm;
      Fp(k, L) += h;
      Fm(k, L) -= h;
      law.evaluate(Fp, state, Pp, nullptr, out);
      law.evaluate(Fm, state, Pm, nullptr, out);
      const Mat2 d = (Pp - Pm) / (2 * h);
      for (int i = 0; i < 2; ++i)
        for (int J = 0; J < 2; ++J) Afd(2 * i + J, 2 * k + L) = d(i, J);
    }
  return (A - Afd).norm() / A.norm();
}

std::vector<double> initial(const PointwiseLaw& law) {
  std::vector<double> s(law.state_size());
  law.initial_state(s);
  return s;
}

Mat2 make_F(double a, double b, double c, double d) {
  Mat2 F;
  F << a, b, c, d;
  return F;
}

}  // namespace

TEST_CASE("linear elastic tangent, both strain measures", "[fem][laws]") {
  auto el = make_linear_elastic({200.0, 0.25});
  for (auto m : {StrainMeasure::linear, StrainMeasure::green_lagrange}) {
    auto law = with_strain_measure(el, m);
    const double e = tangent_error(*law, make_F(1.05, 0.1, -0.07, 0.93), initial(*law));
    INFO("relative tangent error " << e);
    CHECK(e < 1e-6);
  }
}

TEST_CASE("neo-Hookean tangent", "[fem][laws]") {
  auto law = make_neo_hookean({10.0, 0.35});
  for (const Mat2& F : {make_F(1.3, 0.2, -0.1, 0.8), make_F(0.7, -0.4, 0.3, 1.1)}) {
    const double e = tangent_error(*law, F, initial(*law));
    INFO("relative tangent error " << e);
    CHECK(e < 1e-6);
  }
}

TEST_CASE("Drucker-Prager: elastic, cone (softening and residual) and apex branches",
          "[fem][laws]") {
  DruckerPragerParameters p;
  p.young = 1000;
  p.poisson = 0.3;
  p.cohesion = 1.0;
  p.friction_deg = 30;
  p.dilatancy_deg = 10;
  p.softening_modulus = -50;
  p.residual_cohesion = 0.2;
  auto dp = make_drucker_prager(p);
  for (auto m : {StrainMeasure::linear, StrainMeasure::green_lagrange}) {
    auto law = with_strain_measure(dp, m);
    const auto s0 = initial(*law);
    std::vector<double> out(law->state_size());
    Mat2 P;
    // Elastic: tiny strain.
    CHECK(tangent_error(*law, make_F(1.0001, 0.0, 0.0, 0.9999), s0) < 1e-6);
    // Plastic shear with softening active (c between residual and c0).
    const Mat2 F_shear = make_F(0.996, 0.004, 0.003, 1.001);
    law->evaluate(F_shear, s0, P, nullptr, out);
    const double k = law->output("equivalent_plastic_strain", out);
    const double c = law->output("cohesion", out);
    INFO("shear: k = " << k << ", c = " << c);
    REQUIRE(k > 0);
    REQUIRE(c < 1.0);
    REQUIRE(c > 0.2);
    const double e_soft = tangent_error(*law, F_shear, s0);
    INFO("softening branch tangent error " << e_soft);
    CHECK(e_soft < 1e-6);
    // From a softened state, further loading at the residual cohesion.
    const Mat2 F_big = make_F(0.97, 0.03, 0.02, 1.01);
    law->evaluate(F_big, s0, P, nullptr, out);
    REQUIRE(law->output("cohesion", out) == Approx(0.2));
    CHECK(tangent_error(*law, F_big, s0) < 1e-6);
    // Apex: strong isotropic extension.
    const Mat2 F_apex = make_F(1.0012, 0.0, 0.0, 1.0012);  // softening still active
    law->evaluate(F_apex, s0, P, nullptr, out);
    const Mat2 S = m == StrainMeasure::linear ? P : Mat2(F_apex.inverse() * P);
    CHECK(std::abs(S(0, 0) - S(1, 1)) < 1e-9);
    CHECK(tangent_error(*law, F_apex, s0) < 1e-6);
  }
}

TEST_CASE("Drucker-Prager with friction 0 is von Mises: sqrt(J2) = c on yield", "[fem][laws]") {
  DruckerPragerParameters p;
  p.young = 1000;
  p.poisson = 0.3;
  p.cohesion = 1.0;
  p.friction_deg = 0;
  p.dilatancy_deg = 0;
  p.softening_modulus = 0;
  auto law = with_strain_measure(make_drucker_prager(p), StrainMeasure::linear);
  std::vector<double> s0(law->state_size()), out(law->state_size());
  law->initial_state(s0);
  Mat2 P;
  law->evaluate(make_F(1.0, 0.01, 0.0, 1.0), s0, P, nullptr, out);
  const double s33 = law->output("stress_33", out);
  const double p_mean = (P.trace() + s33) / 3;
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  s.topLeftCorner<2, 2>() = P - p_mean * Mat2::Identity();
  s(2, 2) = s33 - p_mean;
  CHECK(std::sqrt(0.5 * (s.array() * s.array()).sum()) == Approx(1.0).epsilon(1e-10));
  CHECK(tangent_error(*law, make_F(1.0, 0.01, 0.0, 1.0), s0) < 1e-6);
}

TEST_CASE("law parameter validation", "[fem][laws]") {
  CHECK_THROWS_AS(make_linear_elastic({-1.0, 0.3}), Error);
  CHECK_THROWS_AS(make_neo_hookean({1.0, 0.5}), Error);
  DruckerPragerParameters p;
  p.softening_modulus = -1e9;
  CHECK_THROWS_AS(make_drucker_prager(p), Error);
}
