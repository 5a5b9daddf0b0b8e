// Linear elasticity and neo-Hookean hyperelasticity, plane strain.
#include <cmath>

#include "femdem/fem/laws.hpp"

namespace femdem::fem {

namespace {

void check_elastic(const LinearElasticParameters& p, const std::string& law) {
  if (!(p.young > 0)) throw Error(law + ": young modulus E must be > 0");
  if (!(p.poisson > -1.0 && p.poisson < 0.5))
    throw Error(law + ": poisson ratio must be in (-1, 0.5)");
}

class LinearElastic final : public StrainStressLaw {
 public:
  explicit LinearElastic(const LinearElasticParameters& p)
      : mu_(p.young / (2 * (1 + p.poisson))),
        lambda_(p.young * p.poisson / ((1 + p.poisson) * (1 - 2 * p.poisson))) {}
  std::string name() const override { return "linear_elastic"; }
  void evaluate(const Mat2& eps, std::span<const double>, Mat2& sigma, double& sigma33, Mat4* D,
                std::span<double>) const override {
    const double tr = eps.trace();
    sigma = lambda_ * tr * Mat2::Identity() + 2 * mu_ * eps;
    sigma33 = lambda_ * tr;
    if (D) {
      D->setZero();
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int k = 0; k < 2; ++k)
            for (int l = 0; l < 2; ++l)
              (*D)(2 * i + j, 2 * k + l) =
                  lambda_ * (i == j) * (k == l) + mu_ * ((i == k) * (j == l) + (i == l) * (j == k));
    }
  }

 private:
  double mu_, lambda_;
};

class NeoHookean final : public PointwiseLaw {
 public:
  explicit NeoHookean(const LinearElasticParameters& p)
      : mu_(p.young / (2 * (1 + p.poisson))),
        lambda_(p.young * p.poisson / ((1 + p.poisson) * (1 - 2 * p.poisson))) {}
  std::string name() const override { return "neo_hookean"; }
  void evaluate(const Mat2& F, std::span<const double>, Mat2& P, Mat4* A,
                std::span<double>) const override {
    const double J = F.determinant();
    if (!(J > 0)) throw EvaluationFailure("neo_hookean: det F = " + std::to_string(J) + " <= 0");
    const Mat2 Finv = F.inverse();
    const Mat2 FinvT = Finv.transpose();
    const double lnJ = std::log(J);
    P = mu_ * (F - FinvT) + lambda_ * lnJ * FinvT;
    if (A) {
      // dF^-T_iJ/dF_kL = -Finv_Jk Finv_Li ; d lnJ / dF_kL = Finv_Lk.
      for (int i = 0; i < 2; ++i)
        for (int J2 = 0; J2 < 2; ++J2)
          for (int k = 0; k < 2; ++k)
            for (int L = 0; L < 2; ++L)
              (*A)(2 * i + J2, 2 * k + L) = mu_ * (i == k) * (J2 == L) +
                                            (mu_ - lambda_ * lnJ) * Finv(J2, k) * Finv(L, i) +
                                            lambda_ * Finv(J2, i) * Finv(L, k);
    }
  }

 private:
  double mu_, lambda_;
};

}  // namespace

std::shared_ptr<StrainStressLaw> make_linear_elastic(const LinearElasticParameters& p) {
  check_elastic(p, "linear_elastic");
  return std::make_shared<LinearElastic>(p);
}

std::shared_ptr<PointwiseLaw> make_neo_hookean(const LinearElasticParameters& p) {
  check_elastic(p, "neo_hookean");
  return std::make_shared<NeoHookean>(p);
}

}  // namespace femdem::fem
