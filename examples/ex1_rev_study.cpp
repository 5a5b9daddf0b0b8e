// femdem example 1: an REV study with libdem alone.
//
// Prepares a small periodic REV of cohesive-frictional disks at the confining pressure sigma2,
// compresses it along the biaxial path (axial strain imposed, lateral stress held at sigma2) and
// prints the stress ratio q/sigma2 with the micro quantities along the way.
//   build/bin/ex1_rev_study [n_grains] [final_strain]
// Checks (exit 1 if one fails): the prepared REV is at p = sigma2; the lateral stress stays at
// sigma2 along the path (the stress servo); q rises from 0; bonds only break, never heal.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "femdem/dem/load_path.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"

int main(int argc, char** argv) {
  using namespace femdem::dem;
  // 1. The REV configuration: every key defaults to the paper's value (docs/rev-config.md);
  //    REV units are a = 1 (mean diameter), rho = 1, sigma2 = 1.
  RevConfig config;
  config.n_grains = argc > 1 ? std::atoi(argv[1]) : 100;
  config.seed = 7;
  const double final_strain = argc > 2 ? std::atof(argv[2]) : 0.02;

  // 2. Prepare it: random gas, isotropic compaction to sigma2, bonds switched on (docs/dem.md).
  PreparationReport report;
  Rev rev(prepare_rev(config, &report));
  std::printf("prepared %d grains: packing %.4f, z %.3f, %llu bonds, %.2f s\n", config.n_grains,
              report.packing_fraction, report.coordination,
              (unsigned long long)report.bonds_at_reference, report.wall_seconds);

  // 3. The loading path: biaxial compression at inertial number 1e-3, one observation every
  //    0.2 % of axial strain.
  PathOptions path;
  path.rate = 1e-3;
  path.final_strain = final_strain;
  path.output_every = 0.002;

  // 4. Run it, observing the REV: stress (compression positive), coordination, cement.
  int failures = 0;
  double q_first = NAN, q_peak = -1e9, cemented_last = 2.0;
  std::printf("%8s %9s %9s %9s %7s %9s\n", "eps11", "q/s2", "p/s2", "s22/s2", "z", "cemented");
  run_path(rev, PathKind::kBiaxial, path, [&](const Rev& r) {
    const RevMeasures m = measure(r);
    const double s11 = -m.stress(0, 0), s22 = -m.stress(1, 1), q = s11 - s22;
    std::printf("%8.4f %9.4f %9.4f %9.4f %7.3f %9.4f\n", path_strain(r, PathKind::kBiaxial), q,
                m.pressure, s22, m.coordination, m.cemented_fraction);
    if (std::isnan(q_first)) q_first = q;
    q_peak = std::max(q_peak, q);
    // 5. Physics checks. The servo holds sigma22 at sigma2 (a few % of REV noise);
    if (std::abs(s22 - 1.0) > 0.1) ++failures, std::printf("  FAIL: lateral stress %g\n", s22);
    //    bonds break under load but never form again.
    if (m.cemented_fraction > cemented_last + 1e-12)
      ++failures, std::printf("  FAIL: cemented fraction grew\n");
    cemented_last = m.cemented_fraction;
  });
  const RevMeasures end = measure(rev);
  std::printf("initial q/s2 %.4f, peak q/s2 %.4f, final p/s2 %.4f\n", q_first, q_peak,
              end.pressure);
  if (std::abs(q_first) > 0.05)
    ++failures, std::printf("FAIL: the prepared REV is not isotropic\n");
  if (!(q_peak > 0.3)) ++failures, std::printf("FAIL: q did not rise under compression\n");
  std::printf(failures ? "ex1: %d check(s) FAILED\n" : "ex1: all checks passed\n", failures);
  return failures ? 1 : 0;
}
