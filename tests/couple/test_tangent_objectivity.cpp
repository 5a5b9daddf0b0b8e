// Objectivity of every REV tangent (docs/couple.md "Tangents"): a superposed rigid spin W only
// turns the stress, d sigma = W sigma - sigma W, so c:W must be that and not a stiffness response.
#include <catch2/catch.hpp>

#include "couple_test_support.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/rev.hpp"

using namespace femdem;

namespace {

using couple::test::small_rev;

Eigen::Vector4d contract(const Eigen::Matrix4d& c, const Eigen::Matrix2d& G) {
  const Eigen::Vector4d g(G(0, 0), G(0, 1), G(1, 0), G(1, 1));
  return c * g;
}

Eigen::Matrix2d unflat(const Eigen::Vector4d& v) {
  return (Eigen::Matrix2d() << v(0), v(1), v(2), v(3)).finished();
}

// The unit spin W and a pure shear D of the same (Frobenius) size.
const Eigen::Matrix2d kSpin = (Eigen::Matrix2d() << 0.0, -1.0, 1.0, 0.0).finished();
const Eigen::Matrix2d kShear = (Eigen::Matrix2d() << 0.0, 1.0, 1.0, 0.0).finished();

// |c:W - (W sigma - sigma W)| / |c:D| for a spatial tangent c at stress sigma.
double spatial_spin_error(const Eigen::Matrix4d& c, const Eigen::Matrix2d& sigma) {
  const Eigen::Matrix2d spin = unflat(contract(c, kSpin));
  const Eigen::Matrix2d objective = kSpin * sigma - sigma * kSpin;
  return (spin - objective).norm() / unflat(contract(c, kShear)).norm();
}

// What a spin does to libdem's contacts besides turning them: the contact points of a pair are
// the overlap delta apart, so co-rotating grains slip by du_t = -theta delta and the sticking
// springs load by kt theta delta. d sigma for theta = 1: -(1/S) sum kt delta t (x) l.
Eigen::Matrix2d spin_slip_stress(const dem::Rev& rev) {
  const dem::RevState& s = rev.state();
  Eigen::Matrix2d sum = Eigen::Matrix2d::Zero();
  for (std::size_t k = 0; k < s.pair_first.size(); ++k) {
    const Eigen::Vector2d l = rev.branch(s.pair_first[k], s.pair_second[k]);
    const double overlap = s.radius[s.pair_first[k]] + s.radius[s.pair_second[k]] - l.norm();
    if (!(overlap > 0.0) || (s.pair_flags[k] & dem::kSliding)) continue;
    const Eigen::Vector2d n = l.normalized(), t(-n.y(), n.x());
    sum += s.material.tangential_stiffness * overlap * t * l.transpose();
  }
  return -sum / rev.cell_area();
}

}  // namespace

// The spatial tangents of the contact network, sliding contacts included: the affine one on a
// deformed cell too (it needs no equilibrium); the condensed one, whose grains move to the new
// equilibrium, on the prepared (equilibrated) REV.
TEST_CASE("objectivity: the spatial tangents turn sigma under a pure spin", "[couple]") {
  // At rest, so that libdem's contact stress has no dashpot part (the tangents' sigma has none).
  dem::RevState s = small_rev();
  std::fill(s.vx.begin(), s.vx.end(), 0.0);
  std::fill(s.vy.begin(), s.vy.end(), 0.0);
  std::fill(s.omega.begin(), s.omega.end(), 0.0);
  s.velocity_gradient.setZero();
  const dem::Rev prepared(s);
  s.h = (Eigen::Matrix2d() << 1.01, 0.02, -0.01, 0.98).finished() * s.h;
  s.material.friction = 1e6;  // no contact of the deformed cell over its Coulomb limit: libdem
                              // would clip it in the contact stress, the tangent would not
  const dem::Rev deformed(s);
  const double elastic =
      spatial_spin_error(couple::contact_spatial_tangent(prepared), prepared.contact_stress());
  const double elastic_deformed =
      spatial_spin_error(couple::contact_spatial_tangent(deformed), deformed.contact_stress());
  const double condensed =
      spatial_spin_error(couple::condensed_spatial_tangent(prepared), prepared.contact_stress());
  std::cout << "spin error (spatial): elastic " << elastic << ", on a deformed cell "
            << elastic_deformed << ", condensed " << condensed << "\n";
  CHECK(elastic < 0.01);
  CHECK(condensed < 0.01);
  // On the deformed cell the overlaps are large (the 2 % compression is not relaxed) and so is
  // the slip term; the spin response is exactly the turn plus that term.
  const Eigen::Matrix2d sigma = deformed.contact_stress();
  const Eigen::Matrix2d spin = unflat(contract(couple::contact_spatial_tangent(deformed), kSpin));
  const Eigen::Matrix2d expected = kSpin * sigma - sigma * kSpin + spin_slip_stress(deformed);
  INFO("c:W =\n" << spin << "\nW sigma - sigma W + slip =\n" << expected);
  CHECK((spin - expected).norm() < 1e-10 * sigma.norm());
}

// The material tangents A = dP/dF the law hands the FEM, for every kind offered: at F, a spin
// dF = W F gives dP = W P (P(Q F) = Q P(F)).
TEST_CASE("objectivity: every tangent kind gives dP = W P under a pure spin", "[couple]") {
  couple::RevLawOptions o;
  o.sigma2 = 100.0;
  o.inertial_number = 1e-3;
  o.unbalanced_tolerance = 1e-4;
  o.kinetic_tolerance = 1e-8;
  o.max_relax_steps = 100000;
  o.perturbation = 1e-5;
  o.threads = 1;
  const Eigen::Matrix2d F = (Eigen::Matrix2d() << 0.998, 1e-3, -5e-4, 1.001).finished();
  for (const couple::TangentKind kind :
       {couple::TangentKind::elastic, couple::TangentKind::condensed,
        couple::TangentKind::perturbation}) {
    couple::RevLawOptions k = o;
    k.tangent = kind;
    const couple::PointResult r = couple::evaluate_rev_point(small_rev(), F, true, k, nullptr);
    REQUIRE(r.failure.empty());
    const Eigen::Matrix2d spin = unflat(contract(r.A, kSpin * F));
    const Eigen::Matrix2d shear = unflat(contract(r.A, kShear * F));
    const double error = (spin - kSpin * r.P).norm() / shear.norm();
    std::cout << "spin error (material), " << couple::to_string(kind) << ": " << error << "\n";
    INFO(couple::to_string(kind) << ": |A:(W F) - W P| / |A:(D F)| = " << error);
    CHECK(error < 0.01);
  }
}
