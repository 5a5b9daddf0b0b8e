// femdem example 3: a constitutive law of your own, used by libfem.
//
// Saint Venant-Kirchhoff hyperelasticity, written here as a fem::PointwiseLaw (the interface of
// every pointwise law, docs/fem.md "Constitutive seam"): S = lambda tr(E) I + 2 mu E with the
// Green-Lagrange strain E = (F^T F - I)/2, P = F S, and its consistent tangent A = dP/dF.
// A block is compressed between rollers (oedometric: F = diag(1, l) exactly), where
//   P_yy = l S_yy = l (lambda + 2 mu) (l^2 - 1) / 2,
// and Newton must converge quadratically if the tangent is right.
//   build/bin/ex3_custom_law
#include <cmath>
#include <cstdio>

#include "femdem/fem/material.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

namespace {

using femdem::fem::Mat2;
using femdem::fem::Mat4;

// 1. The law: stateless (state_size() = 0), plane strain (F33 = 1, E33 = 0).
class SaintVenantKirchhoff final : public femdem::fem::PointwiseLaw {
 public:
  SaintVenantKirchhoff(double lambda, double mu) : lambda_(lambda), mu_(mu) {}
  std::string name() const override { return "saint_venant_kirchhoff"; }

  void evaluate(const Mat2& F, std::span<const double>, Mat2& P, Mat4* A,
                std::span<double>) const override {
    const Mat2 I = Mat2::Identity();
    const Mat2 E = 0.5 * (F.transpose() * F - I);
    const Mat2 S = lambda_ * E.trace() * I + 2.0 * mu_ * E;
    P = F * S;
    if (!A) return;
    // 2. The tangent, A_iJkL = dP_iJ/dF_kL = delta_ik S_JL + F_iM C_MJNL F_kN, with
    //    C_MJNL = lambda delta_MJ delta_NL + mu (delta_MN delta_JL + delta_ML delta_JN).
    //    Row 2i+J, column 2k+L (libfem's Mat4 convention).
    for (int i = 0; i < 2; ++i)
      for (int J = 0; J < 2; ++J)
        for (int k = 0; k < 2; ++k)
          for (int L = 0; L < 2; ++L) {
            double a = (i == k) ? S(J, L) : 0.0;
            for (int M = 0; M < 2; ++M)
              for (int N = 0; N < 2; ++N) {
                const double C = lambda_ * (M == J) * (N == L) +
                                 mu_ * ((M == N) * (J == L) + (M == L) * (J == N));
                a += F(i, M) * C * F(k, N);
              }
            (*A)(2 * i + J, 2 * k + L) = a;
          }
  }

 private:
  double lambda_, mu_;
};

}  // namespace

int main() {
  using namespace femdem::fem;
  // 3. The law's parameters and the mesh: a 1 x 1 square of 3 x 3 Q8.
  const double lambda = 400.0, mu = 300.0;
  RectangleSpec spec;
  spec.nx = spec.ny = 3;
  const Mesh mesh = make_rectangle_mesh(spec);

  // 4. Wrap the law (PointwiseMaterial keeps the trial/converged states of every point) and
  //    build a large-strain solver with it.
  auto law = std::make_shared<SaintVenantKirchhoff>(lambda, mu);
  StaticSolver solver(mesh, Kinematics::large,
                      {{"domain", std::make_shared<PointwiseMaterial>(law)}});

  // 5. Oedometric compression by 20 %: bottom and top move vertically only, sides on rollers.
  Stage stage;
  stage.increments = 4;
  ImposedDisplacement bottom{"bottom", {}}, top{"top", {}}, left{"left", {}}, right{"right", {}};
  bottom.component[1].active = true;
  top.component[1].active = true;
  top.component[1].total = -0.2 * spec.height;
  left.component[0].active = right.component[0].active = true;
  stage.displacements = {bottom, top, left, right};

  // 6. Run, recording the Newton residuals: with the exact tangent the last iterations of an
  //    increment converge quadratically (r_{k+1} <= C r_k^2). The solver's predictor
  //    extrapolates the last increment's displacement, exact here after the first increment
  //    (the field is homogeneous and linear in the load), so those need no iteration.
  int failures = 0;
  solver.run_stage(stage, [&](const IncrementReport& r) {
    std::printf("increment %d  iterations %d  relative residuals", r.increment, r.iterations);
    for (const auto& it : r.history) std::printf(" %.2e", it.residual_norm / it.reference_force);
    std::printf("\n");
    if (r.iterations > 6) ++failures, std::printf("  FAIL: too many iterations\n");
    const auto& h = r.history;
    for (std::size_t k = 1; k + 1 < h.size(); ++k) {
      const double rk = h[k].residual_norm / h[k].reference_force;
      const double rk1 = h[k + 1].residual_norm / h[k + 1].reference_force;
      if (rk < 1e-2 && rk1 > 1e-13 && rk1 > 10.0 * rk * rk)
        ++failures, std::printf("  FAIL: not quadratic (%.2e after %.2e)\n", rk1, rk);
    }
  });

  // 7. Check the stress against the closed form.
  const double l = 0.8, P_yy = l * (lambda + 2 * mu) * (l * l - 1) / 2;
  const double reaction = solver.reaction("top").y();
  std::printf("top reaction %.9g, exact P_yy * width %.9g\n", reaction, P_yy * spec.width);
  if (std::abs(reaction - P_yy * spec.width) > 1e-8 * std::abs(P_yy))
    ++failures, std::printf("FAIL: reaction\n");
  std::printf(failures ? "ex3: %d check(s) FAILED\n" : "ex3: all checks passed\n", failures);
  return failures ? 1 : 0;
}
