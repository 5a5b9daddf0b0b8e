// libcouple: the DEM REV as a FEM material (SPEC.md §5). Small REVs (60 grains) keep it fast.
#include <catch2/catch.hpp>

#include "couple_test_support.hpp"

#include <cmath>

#include "contact_loop.hpp"  // libdem/src: the contact loop itself, for the affine stress
#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

using namespace femdem;
using couple::RevLawOptions;
using couple::RevMaterial;

namespace {

using couple::test::small_rev;

RevLawOptions fast_options(int threads = 1) {
  RevLawOptions o;
  o.sigma2 = 100.0;
  o.inertial_number = 1e-2;  // few DEM steps per evaluation: a test, not a physics run
  o.unbalanced_tolerance = 1e-2;
  o.kinetic_tolerance = 1e-4;
  o.max_relax_steps = 2000;
  o.threads = threads;
  return o;
}

Eigen::Matrix2d trial_F(double scale = 1.0) {
  Eigen::Matrix2d F;
  F << 1.0 - 3e-3 * scale, 1e-3 * scale, -5e-4 * scale, 1.0 + 1e-3 * scale;
  return F;
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
}

// The frozen-contact affine stress: grain centres follow x -> (I + G) x (reduced coordinates
// kept, h -> (I + G) h), every grain turned by the continuum spin theta = (G21 - G12)/2, contact
// set and flags frozen. Evaluated by libdem's own contact loop, one step of dt = 1 with the
// velocity gradient G and the spins theta, so that the tangential springs take libdem's
// contact-point slip t.(G l) - theta (r1 + r2) at the moved geometry (no damping: the normal
// velocity n.G l would add a dashpot force).
Eigen::Matrix2d affine_stress(const dem::RevState& base, const Eigen::Matrix2d& G) {
  dem::RevState s = base;
  s.h = (Eigen::Matrix2d::Identity() + G) * base.h;
  const double theta = 0.5 * (G(1, 0) - G(0, 1));
  const std::vector<double> omega(s.size(), theta), zero(s.size(), 0.0);
  const std::vector<double> no_damping(s.pair_first.size(), 0.0);
  std::vector<double> fx(s.size(), 0.0), fy(s.size(), 0.0), tq(s.size(), 0.0);
  const double dt = 1.0;
  const dem::detail::ContactLoopInput in{s.sx.data(),
                                         s.sy.data(),
                                         zero.data(),
                                         zero.data(),
                                         omega.data(),
                                         s.radius.data(),
                                         no_damping.data(),
                                         s.pair_first.data(),
                                         s.pair_second.data(),
                                         s.tangential_force.data(),
                                         s.pair_flags.data(),
                                         s.size(),
                                         s.pair_first.size(),
                                         s.h(0, 0),
                                         s.h(0, 1),
                                         s.h(1, 0),
                                         s.h(1, 1),
                                         G(0, 0) / dt,
                                         G(0, 1) / dt,
                                         G(1, 0) / dt,
                                         G(1, 1) / dt,
                                         dt,
                                         dem::detail::ContactConstants(s.material, dt),
                                         1.0};
  dem::detail::ContactLoopSums sums;
  dem::detail::contact_loop_scalar<false>(in, fx.data(), fy.data(), tq.data(), sums);
  Eigen::Matrix2d sum_fl;
  sum_fl << sums.s00, sums.s01, sums.s10, sums.s11;
  return -sum_fl / std::abs(s.h.determinant());
}

dem::RevState frozen_base() {
  dem::RevState s = small_rev();
  // No velocities (no damping force), no Coulomb limit within reach, no sliding flags.
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.omega.begin(), s.omega.end(), 0.0);
  s.velocity_gradient.setZero();
  s.material.friction = 1e6;
  for (auto& f : s.pair_flags) f &= static_cast<std::uint8_t>(~dem::kSliding);
  return s;
}

}  // namespace

TEST_CASE("restart: the same trial from the same converged state is bitwise identical",
          "[couple]") {
  RevMaterial m({small_rev()}, fast_options());
  m.initialize(2);
  std::vector<fem::Mat2> F{trial_F(), trial_F(-0.5)}, F_other{trial_F(2.0), trial_F(1.5)};
  std::vector<fem::Mat2> P1(2), P2(2), P3(2);
  std::vector<fem::Mat4> A1(2), A2(2), A3(2);
  m.evaluate(F, P1, A1, fem::TangentRequest::consistent);
  m.evaluate(F_other, P2, A2, fem::TangentRequest::consistent);  // a rejected trial
  m.evaluate(F, P3, A3, fem::TangentRequest::consistent);
  for (int q = 0; q < 2; ++q) {
    CHECK(P1[q] == P3[q]);
    CHECK(A1[q] == A3[q]);
    CHECK(P1[q] != P2[q]);
  }
  // Serialized converged states restore the same future.
  m.commit();
  const std::vector<double> saved = m.save_state();
  RevMaterial m2({small_rev()}, fast_options());
  m2.initialize(2);
  m2.load_state(saved);
  m.evaluate(F_other, P1, A1, fem::TangentRequest::none);
  m2.evaluate(F_other, P2, A2, fem::TangentRequest::none);
  for (int q = 0; q < 2; ++q) CHECK(P1[q] == P2[q]);
}

TEST_CASE("elastic tangent = finite differences of the frozen-contact affine stress", "[couple]") {
  const dem::RevState base = frozen_base();
  for (int cohesion = 0; cohesion < 2; ++cohesion) {
    dem::RevState s = base;
    if (!cohesion) s.material.cohesion_force = 0.0;
    s.h = (Eigen::Matrix2d() << 1.01, 0.02, -0.01, 0.98).finished() * s.h;  // a deformed cell
    const dem::Rev rev(s);
    const Eigen::Matrix4d c = couple::contact_spatial_tangent(rev);
    const double eps = 1e-7;
    Eigen::Matrix4d fd;
    for (int k = 0; k < 2; ++k)
      for (int l = 0; l < 2; ++l) {
        Eigen::Matrix2d G = Eigen::Matrix2d::Zero();
        G(k, l) = eps;
        const Eigen::Matrix2d d = (affine_stress(s, G) - affine_stress(s, -G)) / (2 * eps);
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j) fd(2 * i + j, 2 * k + l) = d(i, j);
      }
    INFO("cohesion " << cohesion << "\nc =\n" << c << "\nfd =\n" << fd);
    CHECK(rel(c, fd) < 1e-6);
    // Sign: an axial compression makes sigma11 more compressive (tension positive).
    CHECK(c(0, 0) > 0.0);
    CHECK(c(3, 3) > 0.0);
    // Stress consistency: the tangent's sigma is libdem's contact stress.
    CHECK(rel(affine_stress(s, Eigen::Matrix2d::Zero()), rev.contact_stress()) < 1e-12);
  }
}

TEST_CASE("spatial -> material tangent conversion matches dP/dF (compressible neo-Hookean)",
          "[couple]") {
  const double mu = 3.0, lambda = 5.0;
  auto cauchy = [&](const Eigen::Matrix2d& F) {
    const double J = F.determinant();
    return Eigen::Matrix2d((mu / J) * (F * F.transpose() - Eigen::Matrix2d::Identity()) +
                           (lambda * std::log(J) / J) * Eigen::Matrix2d::Identity());
  };
  Eigen::Matrix2d F0;
  F0 << 1.1, 0.3, -0.2, 0.9;
  const double eps = 1e-6;
  Eigen::Matrix4d c, A_fd;
  for (int k = 0; k < 2; ++k)
    for (int l = 0; l < 2; ++l) {
      Eigen::Matrix2d E = Eigen::Matrix2d::Zero();
      E(k, l) = eps;
      const Eigen::Matrix2d I = Eigen::Matrix2d::Identity();
      const Eigen::Matrix2d ds = (cauchy((I + E) * F0) - cauchy((I - E) * F0)) / (2 * eps);
      const Eigen::Matrix2d dP = (couple::first_piola(cauchy(F0 + E), F0 + E) -
                                  couple::first_piola(cauchy(F0 - E), F0 - E)) /
                                 (2 * eps);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          c(2 * i + j, 2 * k + l) = ds(i, j);
          A_fd(2 * i + j, 2 * k + l) = dP(i, j);
        }
    }
  const Eigen::Matrix4d A = couple::spatial_to_material_tangent(c, cauchy(F0), F0);
  INFO("A =\n" << A << "\nA_fd =\n" << A_fd);
  CHECK(rel(A, A_fd) < 1e-6);
}

TEST_CASE("thread count 1 vs 2: bitwise identical responses", "[couple]") {
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(0.3).toRotationMatrix();
  std::vector<dem::RevState> seeds{small_rev(),
                                   dem::rotated(small_rev(), R, dem::RotationReference::kKeep)};
  std::vector<fem::Mat2> F(6);
  for (int q = 0; q < 6; ++q)
    F[q] = (q % 2 ? R : Eigen::Matrix2d::Identity()) * trial_F(0.3 * q - 0.7);
  std::vector<fem::Mat2> P1(6), P2(6);
  std::vector<fem::Mat4> A1(6), A2(6);
  RevMaterial one(seeds, fast_options(1)), two(seeds, fast_options(2));
  one.initialize(6);
  two.initialize(6);
  one.evaluate(F, P1, A1, fem::TangentRequest::consistent);
  two.evaluate(F, P2, A2, fem::TangentRequest::consistent);
  for (int q = 0; q < 6; ++q) {
    CHECK(P1[q] == P2[q]);
    CHECK(A1[q] == A2[q]);
  }
}

TEST_CASE("a superposed rigid rotation gives P = R P0", "[couple]") {
  RevLawOptions o = fast_options();
  // Fixed relaxation length, so that the number of DEM steps cannot depend on round-off.
  o.unbalanced_tolerance = 0.0;
  o.kinetic_tolerance = 0.0;
  o.max_relax_steps = 500;
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(0.7).toRotationMatrix();
  RevMaterial m0({small_rev()}, o),
      m1({dem::rotated(small_rev(), R, dem::RotationReference::kKeep)}, o);
  m0.initialize(1);
  m1.initialize(1);
  std::vector<fem::Mat2> F0{trial_F()}, F1{R * trial_F()}, P0(1), P1(1);
  std::vector<fem::Mat4> A;
  m0.evaluate(F0, P0, A, fem::TangentRequest::none);
  m1.evaluate(F1, P1, A, fem::TangentRequest::none);
  const double e = rel(P1[0], R * P0[0]);
  INFO("relative difference " << e);
  CHECK(e < 1e-8);
}

TEST_CASE("perturbation tangent = central differences of P(F) with another step", "[couple]") {
  // The library's tangent: forward differences of the REV's P, step 1e-4, every probe driven
  // with the trial's plan. The reference: central differences with half the step, computed here
  // through drive_rev and first_piola with the same plan. A fixed relaxation (tolerances 0,
  // 300 steps) makes P(F) smooth in F (a tolerance-stopped relaxation ends at a step count that
  // jumps with F), and no contact changes status over +-1e-4 of F at this point.
  RevLawOptions o = fast_options();
  o.unbalanced_tolerance = o.kinetic_tolerance = 0.0;
  o.max_relax_steps = 300;
  o.tangent = couple::TangentKind::perturbation;
  o.perturbation = 1e-4;
  const dem::RevState& start = small_rev();
  const Eigen::Matrix2d F = trial_F(0.1);
  const couple::PointResult r = couple::evaluate_rev_point(start, F, true, o, nullptr);
  REQUIRE(r.failure.empty());
  const couple::DrivePlan plan = couple::plan_drive(start, F, o);
  // The trial moves more than the step: its own plan is the one the probes follow.
  REQUIRE(plan.duration >=
          couple::plan_drive(
              start, Eigen::Matrix2d::Identity() + o.perturbation * Eigen::Matrix2d::Identity(), o)
              .duration);
  const double h = 0.5 * o.perturbation;
  dem::Rev probe(start);
  auto P_at = [&](const Eigen::Matrix2d& Fp) {
    return couple::first_piola(o.sigma2 * couple::drive_rev(probe, start, Fp, plan, o).sigma, Fp);
  };
  fem::Mat4 central = fem::Mat4::Zero();
  for (int k = 0; k < 2; ++k)
    for (int L = 0; L < 2; ++L) {
      Eigen::Matrix2d dF = Eigen::Matrix2d::Zero();
      dF(k, L) = h;
      const Eigen::Matrix2d dP = (P_at(F + dF) - P_at(F - dF)) / (2.0 * h);
      for (int i = 0; i < 2; ++i)
        for (int J = 0; J < 2; ++J) central(2 * i + J, 2 * k + L) = dP(i, J);
    }
  const double e = rel(r.A, central);
  INFO("perturbation tangent\n"
       << r.A << "\ncentral differences (h = " << h << ")\n"
       << central << "\nrelative difference " << e);
  // Measured: 3.9e-3 of the largest entry (the forward difference's O(h) term and what is left
  // of the relaxation); 1e-2 is a few times that. A misplaced index, a missing J F^-T or a
  // wrong step is off by order one.
  CHECK(e < 1e-2);
}

TEST_CASE(
    "1x1 Q8 biaxial: Gauss-point stress = stand-alone REV replayed through the same F history",
    "[couple]") {
  // Also with the REVs loaded at 1.5 x their preparation's time step (law.time_step_scale):
  // the replay then starts from the REV with its time step scaled, as dem-run
  // --time-step-scale does, and is driven with its own. That variant relaxes as the scenes of
  // workflows/paper-biaxial/ do (fixed length, capped in proportion to the drive): with the
  // tolerance-based stop the response jumps between Newton iterates (docs/couple.md) and this
  // Newton at 1e-3 is cut below its minimum step at 0.23 % at either time step but the default.
  const double time_step_scale = GENERATE(1.0, 1.5);
  INFO("time step scale " << time_step_scale);
  RevLawOptions o = fast_options();
  o.frame << 0, 1, 1, 0;  // REV axis 1 = FEM y (vertical)
  if (time_step_scale != 1.0) {
    o.loading_time_step = time_step_scale * small_rev().time_step;
    o.unbalanced_tolerance = o.kinetic_tolerance = 0.0;
    o.max_relax_steps = 200;
    o.relax_per_deform_step = 0.3;
  }
  // The affine tangent: on this noisy 60-grain REV at I = 1e-2 the condensed one (the default)
  // stalls past the peak and the step is cut below its minimum (docs/couple.md §2).
  o.tangent = couple::TangentKind::elastic;
  auto material = std::make_shared<RevMaterial>(std::vector<dem::RevState>{small_rev()}, o);
  fem::RectangleSpec spec;
  spec.width = 0.05;
  spec.height = 0.1;
  const fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  fem::NewtonOptions newton;
  newton.residual_tolerance = 1e-3;
  newton.max_iterations = 30;
  // The cycling policy of the scenes (docs/couple.md): past the peak this REV's relaxation noise
  // is above 1e-3, and an attempt that stops decreasing at |R|/ref <= 1e-2 is accepted. Without
  // it only the affine tangent before it turned with the spin converged here: its spurious
  // spin stiffness (docs/couple.md §2) made it about twice as stiff in shear, which damped Newton.
  newton.stall_iterations = 4;
  newton.stall_accept = 1e-2;
  fem::StaticSolver solver(mesh, fem::Kinematics::large, {{"domain", material}}, newton);
  fem::Stage stage;
  stage.duration = 1.0;
  stage.increments = 3;
  fem::ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = -0.003 * spec.height;
  stage.displacements = {bottom, corner, top};
  stage.pressures = {{"left", o.sigma2, o.sigma2}, {"right", o.sigma2, o.sigma2}};
  std::vector<std::vector<Eigen::Matrix2d>> F_history, P_history;
  solver.run_stage(stage, [&](const fem::IncrementReport&) {
    F_history.push_back(solver.deformation_gradients());
    P_history.push_back(solver.stresses());
  });
  REQUIRE(F_history.size() >= 3);  // step growth or cutting may change the count
  const Eigen::Matrix2d Q = o.frame;
  RevLawOptions replay = o;
  replay.loading_time_step = 0.0;
  for (std::size_t q = 0; q < 4; ++q) {
    dem::Rev rev(small_rev());
    dem::RevState state = small_rev();
    state.time_step *= time_step_scale;
    for (std::size_t n = 0; n < F_history.size(); ++n) {
      const Eigen::Matrix2d F = F_history[n][q];
      const couple::PointResponse r = couple::drive_rev(rev, state, Q * F * Q.transpose(), replay);
      state = rev.state();
      const Eigen::Matrix2d P = couple::first_piola(o.sigma2 * Q.transpose() * r.sigma * Q, F);
      INFO("point " << q << " increment " << n << "\nP_fem\n"
                    << P_history[n][q] << "\nP_rev\n"
                    << P);
      CHECK(rel(P, P_history[n][q]) < 1e-13);
    }
  }
  // The REV was compressed vertically: sigma_yy more compressive than the lateral -sigma2.
  const Eigen::Matrix2d P = P_history.back()[0];
  CHECK(-P(1, 1) > 1.05 * o.sigma2);
}

// law.time_step_scale: the drive and the relaxation run at RevLawOptions::loading_time_step
// whatever step the start state carries, the trial state keeps it, and the response is that of
// the same state with its own time step set to it.
TEST_CASE("loading time step: the drive from a prepared REV runs at the law's step", "[couple]") {
  RevLawOptions o = fast_options();
  // A fixed relaxation length (as in the paper scenes), so that its step count is exact.
  o.unbalanced_tolerance = o.kinetic_tolerance = 0.0;
  o.relax_per_deform_step = 0.3;
  const dem::RevState prepared = small_rev();
  o.loading_time_step = 1.5 * prepared.time_step;
  const Eigen::Matrix2d F = trial_F(1.0);
  dem::Rev rev(prepared);
  const couple::PointResponse loaded = couple::drive_rev(rev, prepared, F, o);
  const dem::RevState trial = rev.state();
  CHECK(trial.time_step == o.loading_time_step);
  const couple::DrivePlan plan = couple::plan_drive(prepared, F, o);
  CHECK(loaded.drive_steps ==
        static_cast<std::uint64_t>(std::ceil(plan.duration / o.loading_time_step - 1e-9)));
  CHECK(loaded.relax_steps == plan.relax_cap);
  CHECK(plan.relax_cap == static_cast<std::uint64_t>(0.3 * double(loaded.drive_steps)));

  // Fewer DEM steps than at the prepared step: 1 / 1.5 of them, to the rounding of ceil.
  RevLawOptions own = o;
  own.loading_time_step = 0.0;
  dem::Rev rev_own(prepared);
  const couple::PointResponse at_prepared = couple::drive_rev(rev_own, prepared, F, own);
  CHECK(std::abs(double(loaded.drive_steps) * 1.5 - double(at_prepared.drive_steps)) <= 1.5);

  // The same bits as the state with its time step set to the loading one, driven with its own.
  dem::RevState scaled = prepared;
  scaled.time_step = o.loading_time_step;
  dem::Rev rev_scaled(scaled);
  const couple::PointResponse reference = couple::drive_rev(rev_scaled, scaled, F, own);
  CHECK(loaded.sigma == reference.sigma);
  CHECK(loaded.drive_steps == reference.drive_steps);
  CHECK(loaded.relax_steps == reference.relax_steps);

  // A second drive from the trial (now a converged state at the loading step) changes nothing
  // of the step, with the law's step or with the state's own.
  const Eigen::Matrix2d F2 = trial_F(2.0);
  dem::Rev again(trial), again_own(trial);
  const couple::PointResponse next = couple::drive_rev(again, trial, F2, o);
  const couple::PointResponse next_own = couple::drive_rev(again_own, trial, F2, own);
  CHECK(next.sigma == next_own.sigma);
  CHECK(again.state().time_step == o.loading_time_step);

  RevLawOptions negative = o;
  negative.loading_time_step = -1.0;
  CHECK_THROWS_AS(RevMaterial({prepared}, negative), std::invalid_argument);
}

TEST_CASE("secant tangent: the rank-one update maps the change of F onto the change of P",
          "[couple]") {
  // A stiffness with the structure of the REV's (positive along any change here, not symmetric).
  Eigen::Matrix4d A;
  A << 900, 20, 30, 300, 25, 400, 380, 10, 35, 390, 410, 15, 310, 12, 18, 1200;
  Eigen::Matrix2d s, y;
  s << -1e-3, 2e-4, 1e-4, 4e-4;
  y << -0.5, 0.02, 0.05, 0.1;  // softer than A along s, but still stiffening (s : y > 0)
  auto flat = [](const Eigen::Matrix2d& m) {
    return Eigen::Vector4d(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
  };
  REQUIRE(flat(s).dot(flat(y)) > 0.0);
  const Eigen::Matrix4d updated = couple::secant_corrected_tangent(A, s, y);
  // A' s = y; A' t = A t for t orthogonal to s (the rest of the tangent is the REV's own).
  CHECK((updated * flat(s) - flat(y)).norm() <= 1e-12 * flat(y).norm());
  Eigen::Vector4d t(1.0, 2.0, -3.0, 0.5);
  t -= t.dot(flat(s)) / flat(s).squaredNorm() * flat(s);
  CHECK((updated * t - A * t).norm() <= 1e-12 * (A * t).norm());
  // Left alone: a softening response along s (s : y <= 0), and a change below the noise.
  CHECK(couple::secant_corrected_tangent(A, s, -y) == A);
  const Eigen::Matrix2d tiny = s * (0.5 * couple::kSecantMinChange / s.norm());
  CHECK(couple::secant_corrected_tangent(A, tiny, y) == A);
}

TEST_CASE("secant tangent: RevMaterial corrects the tangent from the converged F and P",
          "[couple]") {
  RevLawOptions plain = fast_options(), secant = plain;
  secant.secant_tangent = true;
  RevMaterial a({small_rev()}, plain), b({small_rev()}, secant);
  a.initialize(1);
  b.initialize(1);
  // The starting point: the state's own F (h h0^-1: I to round-off; the frame is I here) and
  // P = J sigma F^-T.
  const Eigen::Matrix2d F0 = dem::deformation_gradient(b.converged_state(0));
  const Eigen::Matrix2d P0 = couple::first_piola(b.converged_cauchy(0), F0);
  std::vector<fem::Mat2> F{trial_F()}, Pa(1), Pb(1);
  std::vector<fem::Mat4> Aa(1), Ab(1);
  a.evaluate(F, Pa, Aa, fem::TangentRequest::consistent);
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  // The stress is the REV's whatever the tangent: only A changes.
  CHECK(Pa[0] == Pb[0]);
  CHECK(Ab[0] == couple::secant_corrected_tangent(Aa[0], F[0] - F0, Pb[0] - P0));
  CHECK(Ab[0] != Aa[0]);
  // After a commit the secant starts from the committed F and P.
  a.commit();
  b.commit();
  const fem::Mat2 F1 = F[0], P1 = Pb[0];
  F[0] = trial_F(2.0);
  a.evaluate(F, Pa, Aa, fem::TangentRequest::consistent);
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  CHECK(Pa[0] == Pb[0]);
  CHECK(Ab[0] == couple::secant_corrected_tangent(Aa[0], F[0] - F1, Pb[0] - P1));
  // Switched off between increments (femdem run's before_peak): the REV's own tangent again.
  b.set_secant_tangent(false);
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  CHECK(Ab[0] == Aa[0]);
}

TEST_CASE("reuse: the change since the last evaluation, along and across its increment",
          "[couple]") {
  Eigen::Matrix2d s, across;
  s << -1e-3, 2e-4, 2e-4, 5e-4;
  across << 5e-4, 1e-4, -1e-4, 1e-3;  // Frobenius-orthogonal to s
  REQUIRE(std::abs(s.cwiseProduct(across).sum()) < 1e-20);
  across *= s.norm() / across.norm();  // |across| = |s|
  CHECK(couple::reuse_allowed(s, 0.1 * s, 0.1, 0.02));
  CHECK(couple::reuse_allowed(s, -0.1 * s, 0.1, 0.02));
  CHECK_FALSE(couple::reuse_allowed(s, 0.11 * s, 0.1, 0.02));
  CHECK(couple::reuse_allowed(s, 0.05 * s + 0.019 * across, 0.1, 0.02));
  CHECK_FALSE(couple::reuse_allowed(s, 0.05 * s + 0.021 * across, 0.1, 0.02));
  CHECK_FALSE(couple::reuse_allowed(s, 0.021 * across, 0.1, 0.02));
  // A point evaluated where it started (s = 0) keeps its evaluation only for the same F.
  CHECK(couple::reuse_allowed(Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero(), 0.1, 0.02));
  CHECK_FALSE(couple::reuse_allowed(Eigen::Matrix2d::Zero(), 1e-12 * s, 0.1, 0.02));
}

TEST_CASE("reuse: a point close to its last evaluation keeps it, along its chord", "[couple]") {
  RevLawOptions plain = fast_options(), reusing = plain;
  reusing.reuse_along = 0.05;
  reusing.reuse_across = 0.02;
  RevMaterial a({small_rev()}, plain), b({small_rev()}, reusing);
  a.initialize(2);
  b.initialize(2);
  const Eigen::Matrix2d F0 = dem::deformation_gradient(b.converged_state(0));
  std::vector<fem::Mat2> F{trial_F(), trial_F(-0.5)}, Pa(2), Pb(2);
  std::vector<fem::Mat4> Aa(2), Ab(2);
  // The first evaluation from a converged state has nothing to reuse.
  a.evaluate(F, Pa, Aa, fem::TangentRequest::consistent);
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 0);
  CHECK(Pa == Pb);
  CHECK(Aa == Ab);
  const std::vector<fem::Mat2> F_first = F, P_first = Pa;
  const std::vector<fem::Mat4> A_first = Aa;
  // Point 0 moves by 1 % of its increment (reused), point 1 by 20 % (evaluated again).
  F[0] = F_first[0] + 0.01 * (F_first[0] - F0);
  F[1] = F_first[1] + 0.2 * (F_first[1] - F0);
  const std::uint64_t steps_a = a.timing().dem_steps, steps_b = b.timing().dem_steps;
  a.evaluate(F, Pa, Aa, fem::TangentRequest::consistent);
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 1);
  CHECK(b.timing().reused == 1);
  CHECK(b.timing().dem_steps - steps_b < a.timing().dem_steps - steps_a);  // one point driven
  CHECK(Pb[1] == Pa[1]);
  CHECK(Ab[1] == Aa[1]);
  CHECK(Ab[0] == A_first[0]);
  // Along the point's own increment s = F - F_n, its chord: P_n + 1.01 (P - P_n).
  const Eigen::Matrix2d P0 = couple::first_piola(a.converged_cauchy(0), F0);
  CHECK(rel(Pb[0], P_first[0] + 0.01 * (P_first[0] - P0)) < 1e-12);
  CHECK(rel(Pb[0], Pa[0]) < 1e-2);  // close to the REV's own response at F[0]
  // Across s, the tangent: a move orthogonal to s (Frobenius) by 1 % of |s|.
  const Eigen::Matrix2d s0 = F_first[0] - F0;
  Eigen::Matrix2d across;
  across << 1.0, -2.0, 0.5, 3.0;
  across -= (across.cwiseProduct(s0).sum() / s0.squaredNorm()) * s0;
  across *= 0.01 * s0.norm() / across.norm();
  F[0] = F_first[0] + across;
  b.evaluate(F, Pb, Ab, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 2);  // point 1 too: F[1] is where it was last evaluated
  Eigen::Matrix2d linearized = P_first[0];
  for (int i = 0; i < 2; ++i)
    for (int J = 0; J < 2; ++J)
      for (int k = 0; k < 2; ++k)
        for (int L = 0; L < 2; ++L)
          linearized(i, J) += A_first[0](2 * i + J, 2 * k + L) * across(k, L);
  CHECK(rel(Pb[0], linearized) < 1e-12);
  CHECK(Pb[1] == Pa[1]);
  // A reused point's REV stays at the F of its last evaluation: committed, its state is that of
  // a material that evaluated point 0 at F_first[0] and point 1 at F[1].
  b.commit();
  RevMaterial c({small_rev()}, plain);
  c.initialize(2);
  std::vector<fem::Mat2> F_c{F_first[0], F[1]}, Pc(2);
  std::vector<fem::Mat4> Ac(2);
  c.evaluate(F_c, Pc, Ac, fem::TangentRequest::consistent);
  c.commit();
  CHECK(b.converged_state(0).sx == c.converged_state(0).sx);
  CHECK(b.converged_state(1).sx == c.converged_state(1).sx);
  // After the commit the old evaluations are from another converged state: none reused, and the
  // responses are those of c from the same states.
  const std::vector<fem::Mat2> F_next{trial_F(2.0), trial_F(1.0)};
  b.evaluate(F_next, Pb, Ab, fem::TangentRequest::consistent);
  c.evaluate(F_next, Pc, Ac, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 0);
  CHECK(Pb == Pc);
  // The same F again: both reused, P and A unchanged.
  b.evaluate(F_next, Pa, Aa, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 2);
  CHECK(Pa == Pb);
  CHECK(Aa == Ab);
  // An evaluation without a tangent reuses nothing and leaves nothing to reuse (no tangent to
  // linearize with).
  b.evaluate(F_next, Pa, Aa, fem::TangentRequest::none);
  CHECK(b.last_reused() == 0);
  b.evaluate(F_next, Pa, Aa, fem::TangentRequest::consistent);
  CHECK(b.last_reused() == 0);
  CHECK(Pa == Pb);
}

// The two-chord model (law.reuse.previous) is the affine function through the point's three
// known states in their plane, the tangent outside it: exact for an affine material law whose
// linear part is A, and through the known points for any A.
TEST_CASE("reuse with two chords: the affine model through the three known points", "[couple]") {
  Eigen::Matrix4d C;  // an affine law P = P0 + C : F, not symmetric
  C << 3.0, 0.4, -0.2, 1.1, 0.3, 2.0, 0.5, -0.4, 0.1, 0.6, 2.5, 0.2, 0.9, -0.3, 0.1, 4.0;
  Eigen::Matrix2d P0;
  P0 << -1.0, 0.1, 0.2, -1.5;
  auto law = [&](const Eigen::Matrix2d& F) {
    const Eigen::Vector4d f(F(0, 0), F(0, 1), F(1, 0), F(1, 1));
    const Eigen::Vector4d p = C * f;
    Eigen::Matrix2d P = P0;
    P(0, 0) += p(0), P(0, 1) += p(1), P(1, 0) += p(2), P(1, 1) += p(3);
    return P;
  };
  Eigen::Matrix2d F_n = Eigen::Matrix2d::Identity(), F_p, F_e;
  F_p << 0.999, 2e-4, -1e-4, 1.0004;
  F_e << 0.9985, 3e-4, 2e-4, 1.0011;
  const couple::ReuseChords chords{F_e - F_n, law(F_e) - law(F_n), F_e - F_p, law(F_e) - law(F_p)};
  Eigen::Matrix2d out_of_plane;  // a direction orthogonal to the plane of s and t
  out_of_plane << 1e-4, -3e-4, 2e-4, 5e-5;
  const Eigen::Matrix2d t_across =
      chords.t - (chords.s.cwiseProduct(chords.t).sum() / chords.s.squaredNorm()) * chords.s;
  for (const Eigen::Matrix2d* e : {&chords.s, &t_across})
    out_of_plane -= (out_of_plane.cwiseProduct(*e).sum() / e->squaredNorm()) * *e;
  // The split reconstructs d, its rest is orthogonal to s and to t.
  const Eigen::Matrix2d d = 0.1 * chords.s - 0.7 * chords.t + out_of_plane;
  const couple::ChordSplit split = couple::split_on_chords(chords, d);
  CHECK(rel(split.along * chords.s + split.beside * t_across + split.rest, d) < 1e-12);
  CHECK(std::abs(split.rest.cwiseProduct(chords.s).sum()) < 1e-12 * d.squaredNorm());
  CHECK(std::abs(split.rest.cwiseProduct(chords.t).sum()) < 1e-12 * d.squaredNorm());
  CHECK(split.beside == Approx(-0.7).epsilon(1e-9));
  // With A = C the model is the law itself, in and out of the plane.
  CHECK(rel(couple::reused_response(law(F_e), C, chords, d), law(F_e + d)) < 1e-12);
  // With another A (the elastic tangent of a REV is not its response) it still goes through
  // the three known points and is exact in their plane.
  const Eigen::Matrix4d A = 5.0 * Eigen::Matrix4d::Identity();
  CHECK(rel(couple::reused_response(law(F_e), A, chords, Eigen::Matrix2d::Zero()), law(F_e)) <
        1e-12);
  CHECK(rel(couple::reused_response(law(F_e), A, chords, F_n - F_e), law(F_n)) < 1e-12);
  CHECK(rel(couple::reused_response(law(F_e), A, chords, F_p - F_e), law(F_p)) < 1e-12);
  const Eigen::Matrix2d in_plane = -0.1 * chords.s + 0.5 * chords.t;  // along s: 0.124
  CHECK(rel(couple::reused_response(law(F_e), A, chords, in_plane), law(F_e + in_plane)) < 1e-12);
  // Outside it, the tangent: the law plus (A - C) : rest.
  const Eigen::Vector4d rest_v(split.rest(0, 0), split.rest(0, 1), split.rest(1, 0),
                               split.rest(1, 1));
  const Eigen::Vector4d error = (A - C) * rest_v;
  Eigen::Matrix2d expected = law(F_e + d);
  expected(0, 0) += error(0), expected(0, 1) += error(1), expected(1, 0) += error(2),
      expected(1, 1) += error(3);
  CHECK(rel(split.rest, out_of_plane) < 1e-9);
  CHECK(rel(couple::reused_response(law(F_e), A, chords, d), expected) < 1e-12);
  // The limits: along s, beside it along t, and the rest against |s|.
  CHECK(couple::reuse_allowed(chords, in_plane, 0.2, 0.02, 1.0));
  CHECK_FALSE(couple::reuse_allowed(chords, in_plane, 0.2, 0.02, 0.4));
  CHECK_FALSE(couple::reuse_allowed(chords, 0.25 * chords.s, 0.2, 0.02, 1.0));
  const Eigen::Matrix2d rest = split.rest * (0.019 * chords.s.norm() / split.rest.norm());
  CHECK(couple::reuse_allowed(chords, in_plane + rest, 0.2, 0.02, 1.0));
  CHECK_FALSE(couple::reuse_allowed(chords, in_plane + 1.2 * rest, 0.2, 0.02, 1.0));
  // t along s (no second direction): one chord, the rest is all of d across s.
  const couple::ReuseChords parallel{chords.s, chords.y, 0.5 * chords.s, 0.5 * chords.y};
  CHECK(couple::split_on_chords(parallel, d).beside == 0.0);
  CHECK(rel(couple::reused_response(law(F_e), A, parallel, d),
            couple::reused_response(law(F_e), A, chords.s, chords.y, d)) < 1e-12);
}

TEST_CASE("reuse with two chords: the material keeps the evaluation before the last one",
          "[couple]") {
  RevLawOptions plain = fast_options(), one = plain;
  one.reuse_along = 0.05;
  one.reuse_across = 0.02;
  RevLawOptions two = one;
  two.reuse_previous = 1.0;
  RevMaterial a({small_rev()}, plain), b({small_rev()}, one), c({small_rev()}, two);
  for (RevMaterial* m : {&a, &b, &c}) m->initialize(1);
  const Eigen::Matrix2d F0 = dem::deformation_gradient(a.converged_state(0));
  std::vector<fem::Mat2> F{trial_F()}, Pa(1), Pb(1), Pc(1);
  std::vector<fem::Mat4> Aa(1), Ab(1), Ac(1);
  auto all = [&](const std::vector<fem::Mat2>& at) {
    a.evaluate(at, Pa, Aa, fem::TangentRequest::consistent);
    b.evaluate(at, Pb, Ab, fem::TangentRequest::consistent);
    c.evaluate(at, Pc, Ac, fem::TangentRequest::consistent);
  };
  all(F);  // the first evaluation: nothing to reuse
  const Eigen::Matrix2d F_p = F[0], P_p = Pa[0];
  // A second evaluation 10 % across its increment: too far for both, evaluated.
  const Eigen::Matrix2d s = F_p - F0;
  Eigen::Matrix2d across;
  across << 1.0, -2.0, 0.5, 3.0;
  across -= (across.cwiseProduct(s).sum() / s.squaredNorm()) * s;
  across *= 0.1 * s.norm() / across.norm();
  F[0] = F_p + across;
  all(F);
  CHECK(b.last_reused() == 0);
  CHECK(c.last_reused() == 0);
  CHECK(Pa == Pc);
  const Eigen::Matrix2d F_e = F[0], P_e = Pa[0];
  // Back half way towards F_p: 5 % of |s| across, outside one chord's 2 %, on the second.
  F[0] = F_e - 0.5 * across;
  all(F);
  CHECK(b.last_reused() == 0);
  CHECK(c.last_reused() == 1);
  CHECK(Pb == Pa);  // one chord: evaluated, the REV's own response
  // The second chord's response is the mean of the two evaluations' (0.5 along t = F_e - F_p).
  CHECK(rel(Pc[0], 0.5 * (P_e + P_p)) < 1e-12);
  CHECK(rel(Pc[0], Pa[0]) < 2e-2);
  CHECK(c.timing().dem_steps < a.timing().dem_steps);
  // After a commit nothing is reused, and the state is the one at F_e (the last evaluation).
  c.commit();
  RevMaterial d({small_rev()}, plain);
  d.initialize(1);
  std::vector<fem::Mat2> F_d{F_e}, Pd(1);
  std::vector<fem::Mat4> Ad(1);
  d.evaluate(F_d, Pd, Ad, fem::TangentRequest::consistent);
  d.commit();
  CHECK(c.converged_state(0).sx == d.converged_state(0).sx);
  F[0] = trial_F(2.0);
  c.evaluate(F, Pc, Ac, fem::TangentRequest::consistent);
  d.evaluate(F, Pd, Ad, fem::TangentRequest::consistent);
  CHECK(c.last_reused() == 0);
  CHECK(Pc == Pd);
}

// Hill-Mandel at one Gauss point: the macro work sum 1/2 (P_n + P_n+1) : (F_n+1 - F_n) (per unit
// reference area) against the work done on the REV cell along its own path. They differ by the
// stress the REV carries during its drive beyond its relaxed end states (rate effect), which
// vanishes with the inertial number; the trapezoid error vanishes with the increment size.
TEST_CASE("Hill-Mandel: macro work = REV cell work, to a rate effect that vanishes with I",
          "[couple]") {
  auto error_for = [](double inertial_number, int increments) {
    RevLawOptions o = fast_options();
    o.inertial_number = inertial_number;
    o.unbalanced_tolerance = 1e-3;
    o.kinetic_tolerance = 1e-6;
    o.max_relax_steps = 20000;
    RevMaterial material({small_rev()}, o);
    material.initialize(1);
    std::vector<double> sigma(1), work(1);
    fem::Mat2 P_last;
    material.output("cauchy_xx", sigma);
    P_last(0, 0) = sigma[0];
    material.output("cauchy_yy", sigma);
    P_last(1, 1) = sigma[0];
    material.output("cauchy_xy", sigma);
    P_last(0, 1) = P_last(1, 0) = sigma[0];
    material.output("work_density", work);
    const double work0 = work[0];
    fem::Mat2 F_last = fem::Mat2::Identity();
    double macro = 0.0;
    for (int k = 1; k <= increments; ++k) {
      fem::Mat2 F = fem::Mat2::Identity();
      F(1, 1) -= 4e-3 * k / increments;  // compression along y ...
      F(0, 0) += 1e-3 * k / increments;  // ... with some lateral extension
      std::vector<fem::Mat2> Fs{F}, Ps(1);
      std::vector<fem::Mat4> As;
      material.evaluate(Fs, Ps, As, fem::TangentRequest::none);
      material.commit();
      macro += (0.5 * (P_last + Ps[0])).cwiseProduct(F - F_last).sum();
      P_last = Ps[0];
      F_last = F;
    }
    material.output("work_density", work);
    const double micro = work[0] - work0;
    REQUIRE(micro > 0.0);
    return std::abs(macro - micro) / micro;
  };
  const double coarse_fast = error_for(1e-2, 4), coarse_slow = error_for(1e-3, 4),
               fine_slow = error_for(1e-3, 16), fine_slower = error_for(2.5e-4, 16);
  INFO("I 1e-2, 4 increments: " << coarse_fast << "; I 1e-3: " << coarse_slow
                                << "; I 1e-3, 16 increments: " << fine_slow);
  CHECK(coarse_slow < coarse_fast);
  CHECK(fine_slower < fine_slow);
  CHECK(fine_slower < 0.01);
  WARN("Hill-Mandel relative gap: I 1e-2 x4 " << coarse_fast << ", I 1e-3 x4 " << coarse_slow
                                              << ", I 1e-3 x16 " << fine_slow << ", I 2.5e-4 x16 "
                                              << fine_slower);
}

// The condensed tangent predicts the relaxed (quasi-static) response of the REV to a small F
// increment: compare with finite differences of the REV relaxed to a tight tolerance, on an REV
// whose contacts cannot slide (mu huge), so that the contact states are those the tangent
// freezes. The affine (elastic) tangent, where the grains cannot rearrange, is stiffer.
TEST_CASE("condensed tangent = finite differences of the relaxed REV; stiffer affine one",
          "[couple]") {
  RevLawOptions o = fast_options();
  o.inertial_number = 1e-3;
  o.unbalanced_tolerance = 1e-6;
  o.kinetic_tolerance = 1e-12;
  o.max_relax_steps = 400000;
  o.perturbation = 1e-6;
  const dem::RevState base = frozen_base();
  auto tangent_of = [&](couple::TangentKind kind) {
    RevLawOptions k = o;
    k.tangent = kind;
    RevMaterial material({base}, k);
    material.initialize(1);
    std::vector<fem::Mat2> F{fem::Mat2::Identity()}, P(1);
    std::vector<fem::Mat4> A(1);
    material.evaluate(F, P, A, fem::TangentRequest::consistent);
    return A[0];
  };
  const fem::Mat4 condensed = tangent_of(couple::TangentKind::condensed);
  const fem::Mat4 affine = tangent_of(couple::TangentKind::elastic);
  const fem::Mat4 relaxed = tangent_of(couple::TangentKind::perturbation);
  INFO("condensed\n" << condensed << "\naffine\n" << affine << "\nrelaxed REV (FD)\n" << relaxed);
  // Compression moduli (A_1111, A_2222) and the shear modulus (A_1212).
  // (Measured: condensed within 0.3 % of the relaxed REV on every entry; the affine tangent 16 %
  // stiffer in compression and 24 % in shear. Its 2.5 times in shear before the grains turned
  // with the spin in it was the spurious spin stiffness, test_tangent_objectivity.cpp.)
  for (int d : {0, 3, 1}) CHECK(condensed(d, d) == Approx(relaxed(d, d)).epsilon(0.02));
  CHECK(rel(condensed, relaxed) < 0.02);
  CHECK(affine(0, 0) > 1.1 * relaxed(0, 0));
  CHECK(affine(3, 3) > 1.1 * relaxed(3, 3));
  CHECK(affine(1, 1) > 1.1 * relaxed(1, 1));
}
