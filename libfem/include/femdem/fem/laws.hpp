#pragma once
// The constitutive laws shipped with libfem (the DEM REV lives in libcouple).
#include <memory>

#include "femdem/fem/material.hpp"

namespace femdem::fem {

/// How a law written in strain/stress pairs (eps, sigma) sees the deformation gradient.
enum class StrainMeasure {
  linear,         ///< eps = sym(F - I), P = sigma (geometrically linear mode)
  green_lagrange  ///< eps = E = (F^T F - I)/2, sigma = S (second Piola-Kirchhoff), P = F S
};

/// A plane-strain law in a strain/stress pair (eps33 = 0). It returns the in-plane stress,
/// sigma33, and the in-plane tangent D = d sigma / d eps (Mat4, index 2i+j, minor symmetric).
class StrainStressLaw {
 public:
  virtual ~StrainStressLaw() = default;
  virtual std::string name() const = 0;
  virtual std::size_t state_size() const { return 0; }
  virtual void initial_state(std::span<double> state) const {}
  virtual void evaluate(const Mat2& eps, std::span<const double> state_in, Mat2& sigma,
                        double& sigma33, Mat4* D, std::span<double> state_out) const = 0;
  virtual std::vector<std::string> output_names() const { return {}; }
  virtual double output(std::string_view field, std::span<const double> state) const;
};

/// Turns a StrainStressLaw into a PointwiseLaw in F through a StrainMeasure. With
/// green_lagrange the result is objective (a superposed rotation rotates P).
/// The state gains one trailing slot: sigma33 of the last converged evaluation.
std::shared_ptr<PointwiseLaw> with_strain_measure(std::shared_ptr<const StrainStressLaw> law,
                                                  StrainMeasure measure);

/// Isotropic linear elasticity, plane strain: sigma = lambda tr(eps) I + 2 mu eps.
struct LinearElasticParameters {
  double young = 1.0;    ///< E > 0
  double poisson = 0.3;  ///< -1 < nu < 0.5
};
std::shared_ptr<StrainStressLaw> make_linear_elastic(const LinearElasticParameters& p);

/// Compressible neo-Hookean, plane strain (F33 = 1):
/// W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2,  P = mu (F - F^-T) + lambda ln J F^-T.
/// mu and lambda from (E, nu) as in linear elasticity.
std::shared_ptr<PointwiseLaw> make_neo_hookean(const LinearElasticParameters& p);

/// Drucker-Prager elastoplasticity with linear cohesion softening, plane strain, additive
/// split of the strain measure, implicit return mapping (cone and apex) with the consistent
/// algorithmic tangent. Yield: sqrt(J2) + eta p - xi c(k) = 0 (p = tr(sigma)/3, tension
/// positive), plastic potential sqrt(J2) + eta_bar p, where eta, xi, eta_bar come from the
/// friction and dilatancy angles by the plane-strain Mohr-Coulomb match
/// eta = 3 tan(phi) / sqrt(9 + 12 tan^2 phi), xi = 3 / sqrt(9 + 12 tan^2 phi).
/// Cohesion: c(k) = max(residual, c0 + H k) for H < 0 (softening), c0 + H k for H >= 0,
/// k = xi * plastic multiplier (equivalent plastic strain). friction = 0 gives von Mises
/// with c the yield stress in shear (sqrt(J2) = c).
struct DruckerPragerParameters {
  double young = 1.0, poisson = 0.3;
  double cohesion = 1.0;           ///< c0 > 0
  double friction_deg = 30.0;      ///< 0 <= phi < 90
  double dilatancy_deg = 0.0;      ///< 0 <= psi <= phi
  double softening_modulus = 0.0;  ///< H = dc/dk; negative for softening
  double residual_cohesion = 0.0;  ///< floor of c when H < 0; 0 <= c_res <= c0
};
std::shared_ptr<StrainStressLaw> make_drucker_prager(const DruckerPragerParameters& p);

}  // namespace femdem::fem
