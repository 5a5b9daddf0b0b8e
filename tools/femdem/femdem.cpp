// femdem: the two-scale FEMxDEM driver. `femdem run --scene scene.yaml --out run/` runs the
// biaxial test with one DEM REV per Gauss point, in-process (docs/couple.md).
#include <cstdio>
#include <cstring>
#include <iostream>

#include "cli.hpp"
#include "femdem/couple/biaxial.hpp"

namespace {
void top_help() {
  std::cout << "usage: femdem <command> [options]\n"
               "Two-scale FEMxDEM model of cohesive granular materials.\n\n"
               "commands:\n"
               "  run     run a biaxial-test scene in-process (femdem run --help)\n";
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    top_help();
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "run") != 0) {
    std::cerr << "femdem: unknown command '" << argv[1] << "'\n(run 'femdem --help' for usage)\n";
    return 2;
  }
  femdem::cli::Arguments args(
      "femdem run",
      "Biaxial compression (SPEC.md §6) of a rectangle of Q8 elements whose Gauss points are DEM\n"
      "REVs. Writes OUT/history.csv (increment, eps11, q_over_s2, epsv, newton_iterations, "
      "wall_s:\n"
      "compression positive), OUT/gauss.csv (Cauchy stress per Gauss point and increment, "
      "physical\n"
      "units, tension positive; principal stresses s1, s2 compression positive) and OUT/rev.h5.");
  args.option("--scene", "scene.yaml", "scene file (keys in docs/couple.md)");
  args.option("--out", "dir", "output folder", "run");
  args.option("--threads", "N",
              "threads for the Gauss-point loop (overrides the scene; 0: all cores)");
  args.parse(argc - 1, argv + 1);
  try {
    femdem::couple::BiaxialScene scene =
        femdem::couple::load_biaxial_scene(args.required("--scene"));
    if (args.has("--threads")) {
      const long long t = args.integer("--threads");
      if (t < 0 || t > 1024) args.usage_error("--threads must be in 0..1024");
      scene.threads = static_cast<int>(t);
    }
    const auto summary = femdem::couple::run_biaxial(scene, args.get("--out"), std::cout);
    std::printf(
        "increments=%d\npeak_q_over_s2=%.6g\neps11_at_peak=%.6g\nnewton_iterations=%d\nwall_s=%."
        "2f\n",
        summary.increments, summary.peak_q_over_s2, summary.eps11_at_peak,
        summary.newton_iterations, summary.wall_s);
  } catch (const std::exception& e) {
    std::cerr << "femdem run: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
