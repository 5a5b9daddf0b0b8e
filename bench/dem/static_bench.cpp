// static-bench: the quasi-static REV against damped dynamics relaxed to the same equilibrium
// (docs/benchmarks.md, "Static equilibrium"). One prepared REV, then
//   1. equilibrium at the prepared cell: Newton (equilibrate) against Rev::relax;
//   2. a biaxial F path F = diag(1 + 0.3 e, 1 - e) in increments of 2.5e-3: per increment the
//      static answer and a dynamic drive (deform_to at the given inertial number) plus
//      relaxation, both to the unbalanced-force ratio 1e-6; their stresses and times.
// usage: static-bench [N_GRAINS] [SEED] [INCREMENTS] [INERTIAL_NUMBER]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "femdem/dem/preparation.hpp"
#include "femdem/dem/static_equilibrium.hpp"

using namespace femdem::dem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

Eigen::Matrix2d biaxial(double e) {
  Eigen::Matrix2d F;
  F << 1.0 + 0.3 * e, 0.0, 0.0, 1.0 - e;
  return F;
}

}  // namespace

int main(int argc, char** argv) {
  RevConfig config;
  config.n_grains = argc > 1 ? std::atoi(argv[1]) : 400;
  config.seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 7;
  const int increments = argc > 3 ? std::atoi(argv[3]) : 4;
  const double inertial = argc > 4 ? std::atof(argv[4]) : 1e-3;
  const Rev prepared(prepare_rev(config));
  const double tolerance = 1e-6;

  // 1. Equilibrium at the prepared cell.
  Rev quasi_static = prepared, dynamic = prepared;
  auto start = std::chrono::steady_clock::now();
  const StaticReport report = equilibrate(quasi_static);
  const double static_s = seconds_since(start);
  start = std::chrono::steady_clock::now();
  const std::uint64_t steps = dynamic.relax(tolerance, 1e300, 10'000'000);
  const double dynamic_s = seconds_since(start);
  std::printf("equilibrium of the prepared REV (N %d, seed %llu), unbalanced force ratio %.1e:\n",
              config.n_grains, static_cast<unsigned long long>(config.seed),
              prepared.unbalanced_force_ratio());
  std::printf("  static:  %.4f s, %d Newton iterations, force %.1e, torque %.1e\n", static_s,
              report.newton_iterations, quasi_static.unbalanced_force_ratio(),
              quasi_static.unbalanced_torque_ratio());
  std::printf("  dynamic: %.4f s, %llu steps, force %.1e, torque %.1e\n", dynamic_s,
              static_cast<unsigned long long>(steps), dynamic.unbalanced_force_ratio(),
              dynamic.unbalanced_torque_ratio());
  std::printf("  |sigma_static - sigma_dynamic| / |sigma| = %.2e\n",
              (quasi_static.contact_stress() - dynamic.contact_stress()).norm() /
                  quasi_static.contact_stress().norm());

  // 2. The biaxial path; the dynamic drive starts from the static equilibrium too.
  dynamic = quasi_static;
  std::printf("\nbiaxial F path, increments of 2.5e-3; dynamic drive at I = %.0e then relaxed\n",
              inertial);
  std::printf(
      "e,static_s,substeps,newton,halvings,crossings,static_s22,dynamic_s,dynamic_steps,"
      "dynamic_s22,gap_s22\n");
  for (int k = 1; k <= increments; ++k) {
    const double e = 2.5e-3 * k;
    start = std::chrono::steady_clock::now();
    const StaticReport r = deform_quasi_statically(quasi_static, biaxial(e));
    const double t_static = seconds_since(start);
    // Strain rate from the inertial number I = rate d sqrt(rho / p), d = 1, rho = 1.
    const double pressure = std::max(1e-3, -0.5 * dynamic.contact_stress().trace());
    const double rate = inertial * std::sqrt(pressure);
    start = std::chrono::steady_clock::now();
    const std::uint64_t before = dynamic.state().steps;
    dynamic.deform_to(biaxial(e), 2.5e-3 / rate);
    dynamic.relax(tolerance, 1e300, 10'000'000);
    const double t_dynamic = seconds_since(start);
    const double s22 = quasi_static.contact_stress()(1, 1), d22 = dynamic.contact_stress()(1, 1);
    std::printf("%.4f,%.3f,%d,%d,%d,%d,%.5f,%.3f,%llu,%.5f,%.2e\n", e, t_static, r.substeps,
                r.newton_iterations, r.halvings, r.crossings, s22, t_dynamic,
                static_cast<unsigned long long>(dynamic.state().steps - before), d22,
                std::abs(s22 - d22) / std::abs(s22));
  }
  return 0;
}
