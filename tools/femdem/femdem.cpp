// femdem: the two-scale FEMxDEM driver. `femdem run --scene scene.yaml --out run/` runs the
// biaxial test with one DEM REV per Gauss point, in-process (docs/couple.md). Without --scene it
// runs the embedded default scene, the quick paper case (workflows/paper-biaxial/quick.yaml).
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli.hpp"
#include "femdem/couple/biaxial.hpp"
#include "femdem_default_scene.inc"  // kDefaultScene, kDefaultSceneName (cmake/)

namespace {
void top_help() {
  std::cout << "usage: femdem <command> [options]\n"
               "Two-scale FEMxDEM model of cohesive granular materials.\n\n"
               "commands:\n"
               "  run     run a biaxial-test scene in-process (femdem run --help)\n";
}

// The embedded scene as a file (load_biaxial_scene reads files; it has no relative paths).
std::filesystem::path write_default_scene() {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("femdem-default-scene-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream out(path);
  out << kDefaultScene;
  if (!out) throw std::runtime_error(path.string() + ": cannot write the default scene");
  return path;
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
      "units, tension positive; principal stresses s1, s2 compression positive) and OUT/rev.h5.\n"
      "Without --scene: the embedded quick paper case (workflows/paper-biaxial/quick.yaml).\n"
      "Progress (increment, Newton iteration, residual, time left) goes to stderr; the summary\n"
      "(increments=, peak_q_over_s2=, ...) to stdout.");
  args.option("--scene", "scene.yaml", "scene file (keys in docs/couple.md) [default: embedded]");
  args.option("--out", "dir", "output folder", "run");
  args.option("--threads", "N",
              "threads for the Gauss-point loop (overrides the scene; 0: all cores)");
  args.flag("--print-default-scene", "print the embedded default scene and exit");
  args.logging_options();
  args.parse(argc - 1, argv + 1);
  if (args.has_flag("--print-default-scene")) {
    std::cout << kDefaultScene;
    return 0;
  }
  using femdem::cli::LogLevel;
  femdem::cli::Progress progress("femdem run", args.log_level());
  std::filesystem::path default_scene;
  try {
    std::filesystem::path scene_file;
    if (args.has("--scene")) {
      scene_file = args.get("--scene");
    } else {
      default_scene = write_default_scene();
      scene_file = default_scene;
      progress.info(std::string("no --scene: running the embedded default scene (") +
                    kDefaultSceneName + ")");
    }
    femdem::couple::BiaxialScene scene = femdem::couple::load_biaxial_scene(scene_file);
    if (!default_scene.empty()) std::filesystem::remove(default_scene);
    if (args.has("--threads")) {
      const long long t = args.integer("--threads");
      if (t < 0 || t > 1024) args.usage_error("--threads must be in 0..1024");
      scene.threads = static_cast<int>(t);
    }
    // Work is measured in axial strain: the solver cuts and grows the increments, so their
    // count is no measure of the work left.
    progress.set_total(scene.axial_strain, "eps11");
    // libfem integrates Q8 with 2 x 2 Gauss points: one REV each (docs/fem.md).
    progress.set_points(4LL * scene.nx * scene.ny);
    scene.newton.on_iteration = [&](const femdem::fem::IterationReport& ir) {
      progress.iteration(ir.iteration, ir.residual_norm, ir.reference_force);
    };
    // run_biaxial logs to a stream: its increment lines feed the progress display; the rest
    // (set-up lines, and the per-iteration lines the scene asks for with log_iterations: true)
    // are information. --log-level debug adds the progress display's own iteration lines.
    femdem::cli::LineStream log([&](const std::string& line) {
      int increment = 0;
      double eps11 = 0.0;
      if (std::sscanf(line.c_str(), "increment %d eps11 %lf", &increment, &eps11) == 2)
        progress.step_done(eps11, line, increment);
      else
        progress.info(line);
    });
    const auto summary = femdem::couple::run_biaxial(scene, args.get("--out"), log);
    progress.finish();
    std::printf(
        "increments=%d\npeak_q_over_s2=%.6g\neps11_at_peak=%.6g\nnewton_iterations=%d\nwall_s=%."
        "2f\n",
        summary.increments, summary.peak_q_over_s2, summary.eps11_at_peak,
        summary.newton_iterations, summary.wall_s);
  } catch (const std::exception& e) {
    progress.finish();
    if (!default_scene.empty()) std::filesystem::remove(default_scene);
    std::cerr << "femdem run: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
