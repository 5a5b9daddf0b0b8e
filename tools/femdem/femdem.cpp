// femdem: the two-scale FEMxDEM driver. `femdem run --scene scene.yaml --out run/` runs the
// biaxial test with one DEM REV per Gauss point, in-process (docs/couple.md).
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>

#include "cli.hpp"
#include "femdem/couple/biaxial.hpp"
#ifdef FEMDEM_WITH_MPI
#include <cstdlib>

#include "femdem/couple/mpi_exchange.hpp"
#endif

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
  args.option("--exchange", "dir",
              "file-based co-simulation: evaluate the Gauss points through request/response files "
              "in this folder, by femdem-rev (docs/cosim.md)");
  args.option("--parts", "K", "co-simulation: femdem-rev parts per evaluation", "1");
  args.option("--launch", "command",
              "co-simulation: shell command run after each request ({request}, {parts}, "
              "{exchange}, {material} substituted); without it, wait for the responses");
  args.option("--wait-s", "seconds", "co-simulation: how long to wait for the responses", "86400");
  args.parse(argc - 1, argv + 1);
  try {
    femdem::couple::BiaxialScene scene =
        femdem::couple::load_biaxial_scene(args.required("--scene"));
    if (args.has("--threads")) {
      const long long t = args.integer("--threads");
      if (t < 0 || t > 1024) args.usage_error("--threads must be in 0..1024");
      scene.threads = static_cast<int>(t);
    }
    std::optional<femdem::couple::FileExchangeOptions> files;
    if (args.has("--exchange")) {
      files.emplace();
      files->directory = args.get("--exchange");
      const long long parts = args.integer("--parts");
      if (parts < 1 || parts > 100000) args.usage_error("--parts must be in 1..100000");
      files->parts = static_cast<int>(parts);
      if (args.has("--launch")) files->launch = args.get("--launch");
      files->wait_seconds = args.number("--wait-s");
    } else if (args.has("--launch")) {
      args.usage_error("--launch needs --exchange");
    }
    femdem::couple::Placement placement;
    placement.files = files ? &*files : nullptr;
#ifdef FEMDEM_WITH_MPI
    // Under mpirun (OpenMPI or a PMI launcher): the Gauss points are spread over the ranks.
    const bool under_mpi =
        std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
    struct MpiSession {
      bool active = false;
      ~MpiSession() {
        if (active) MPI_Finalize();
      }
    } mpi;
    if (under_mpi) {
      if (files) args.usage_error("--exchange and mpirun are alternatives: use one");
      MPI_Init(&argc, &argv);
      mpi.active = true;
      int rank = 0, size = 1;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank);
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      placement.write_outputs = rank == 0;
      placement.make_exchange = [](const std::string&) {
        return std::make_shared<femdem::couple::MpiExchange>(MPI_COMM_WORLD);
      };
      if (rank == 0) std::cout << "MPI: " << size << " ranks share the Gauss points\n";
    }
#endif
    const auto summary =
        femdem::couple::run_biaxial(scene, args.get("--out"), std::cout, placement);
#ifdef FEMDEM_WITH_MPI
    if (!placement.write_outputs) return 0;
#endif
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
