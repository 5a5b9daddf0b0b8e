// femdem: the two-scale FEMxDEM driver. `femdem run --scene scene.yaml --out run/` runs the
// biaxial test with one DEM REV per Gauss point, in-process (docs/couple.md). Without --scene it
// runs the embedded default scene, the quick paper case (workflows/paper-biaxial/quick.yaml).
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>

#include "allocator.hpp"
#include "cli.hpp"
#include "output_guard.hpp"
#include "femdem/couple/biaxial.hpp"
#include "femdem_default_scene.inc"  // kDefaultScene, kDefaultSceneName (cmake/)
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

// SIGTERM / SIGINT: finish the Newton iteration under way, checkpoint the last converged
// increment and exit (docs/restart.md). The handler only sets the flag.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int signal) {
  stop_signal = signal;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The embedded scene as a file (load_biaxial_scene reads files; it has no relative paths).
std::filesystem::path write_default_scene() {
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() /
      ("femdem-default-scene-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream out(path);
  out << kDefaultScene;
  out.close();  // flushed: a full temporary folder shows here
  if (!out) throw std::runtime_error(path.string() + ": cannot write the default scene");
  return path;
}
}  // namespace

int main(int argc, char** argv) {
  femdem::cli::keep_freed_memory_in_process();  // see allocator.hpp: page faults in the tangent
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
      "Biaxial compression (docs/couple.md) of a rectangle of Q8 elements whose Gauss points are "
      "DEM\n"
      "REVs. Writes OUT/history.csv (increment, eps11, q_over_s2, epsv, newton_iterations, "
      "wall_s:\n"
      "compression positive), OUT/gauss.csv (Cauchy stress per Gauss point and increment, "
      "physical\n"
      "units, tension positive; principal stresses s1, s2 compression positive) and OUT/rev.h5.\n"
      "Without --scene: the embedded quick paper case (workflows/paper-biaxial/quick.yaml).\n"
      "Progress (increment, Newton iteration, residual, time left) goes to stderr; the summary\n"
      "(increments=, peak_q_over_s2=, ...) to stdout.\n"
      "A folder holding the results of an earlier run is kept unless --overwrite is given (or\n"
      "--resume continues it); the folder is locked (OUT/.lock) while the run lasts: a second\n"
      "run into it stops at once with 'OUT: in use by another run (pid N)', exit 1.\n"
      "SIGTERM/SIGINT: a checkpoint of the last converged increment, exit 128 + signal.");
  args.option("--scene", "scene.yaml", "scene file (keys in docs/couple.md) [default: embedded]");
  args.option("--out", "dir", "output folder", "run");
  args.option("--resume", "dir",
              "continue the run in this folder from its latest checkpoint (same scene; "
              "placement and threads may differ; docs/restart.md)");
  args.option("--checkpoint-every", "N",
              "write a checkpoint every N increments (0: only on SIGTERM/SIGINT and on "
              "divergence) to OUT/checkpoints/",
              "1");
  args.flag("--overwrite",
            "replace the results of an earlier run in --out (refused without it; the earlier "
            "files stay until the new run writes its own)");
  args.flag("--scene-changed",
            "with --resume: accept a scene that differs from the checkpoint's (e.g. other Newton "
            "or relaxation settings after a divergence; the numbers then differ from an "
            "uninterrupted run)");
  args.option("--threads", "N",
              "threads for the Gauss-point loop (overrides the scene; 0: all cores)");
  args.option("--exchange", "dir",
              "file-based co-simulation: evaluate the Gauss points through request/response files "
              "in this folder, by femdem-rev (docs/cosim.md)");
  args.option("--parts", "K", "co-simulation: femdem-rev parts per evaluation", "1");
  args.option("--launch", "command",
              "co-simulation: shell command run after each request ({request}, {parts}, "
              "{exchange}, {material} substituted); without it, wait for the responses");
  args.option("--servers", "command",
              "co-simulation with REV servers: shell command started once, in the background "
              "({exchange}, {parts} substituted), that runs `femdem-rev --serve {exchange} --part "
              "i/{parts}` for every part; the servers keep the REV states in memory (an "
              "alternative to --launch, docs/cosim.md)");
  args.option("--wait-s", "seconds", "co-simulation: how long to wait for the responses", "86400");
  args.flag("--print-default-scene", "print the embedded default scene and exit");
  args.exit_codes(
      "exit codes: 0 success, 1 runtime failure (message on stderr), 2 usage error, 128 + signal "
      "when stopped by SIGTERM/SIGINT (a checkpoint written: --resume continues)");
  args.logging_options();
  args.parse(argc - 1, argv + 1);
  if (args.has_flag("--print-default-scene")) {
    std::cout << kDefaultScene;
    return 0;
  }
  using femdem::cli::LogLevel;
#ifdef FEMDEM_WITH_MPI
  // Under mpirun (OpenMPI or a PMI launcher) the Gauss points are spread over the ranks
  // (docs/cosim.md); every rank runs the same FEM, rank 0 writes the files and reports.
  struct MpiSession {
    bool active = false;
    int rank = 0, size = 1;
    ~MpiSession() {
      if (active) MPI_Finalize();
    }
  } mpi;
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    MPI_Init(&argc, &argv);
    mpi.active = true;
    MPI_Comm_rank(MPI_COMM_WORLD, &mpi.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &mpi.size);
  }
  femdem::cli::Progress progress("femdem run", mpi.rank == 0 ? args.log_level() : LogLevel::error);
#else
  femdem::cli::Progress progress("femdem run", args.log_level());
#endif
  std::filesystem::path default_scene;
  try {
    std::filesystem::path scene_file;
    // A restart: the scene of the checkpoint, which must not have changed since.
    std::optional<femdem::couple::Checkpoint> resume;
    std::filesystem::path out_dir = args.get("--out");
    if (args.has("--resume") && args.has_flag("--overwrite"))
      args.usage_error("--resume continues a run, --overwrite starts one afresh: use one");
    if (args.has("--resume")) out_dir = args.get("--resume");
    // The folder is checked and locked before anything is read or written in it (one rank
    // writes under MPI: it alone locks).
    femdem::cli::OutputLock lock;
    bool writes_outputs = true;
#ifdef FEMDEM_WITH_MPI
    writes_outputs = mpi.rank == 0;
#endif
    const std::vector<std::string> results = {"history.csv",   "gauss.csv",      "timing.csv",
                                              "rev.h5",        "fields",         "checkpoints",
                                              "diagnosis.txt", "rev-in-band.h5", "rev-outside.h5"};
    if (args.has("--resume") && !std::filesystem::is_directory(out_dir))
      throw std::runtime_error(out_dir.string() + ": no such folder to resume; start with: " +
                               "femdem run --scene S --out " + out_dir.string());
    if (writes_outputs) {
      const bool keep = args.has("--resume") || args.has_flag("--overwrite");
      const bool created = femdem::cli::check_output_folder(out_dir, results, keep);
      lock = femdem::cli::lock_folder(out_dir, created);
      femdem::cli::check_output_folder(out_dir, results, keep);  // not filled meanwhile
    }
    if (args.has("--resume")) {
      if (femdem::couple::run_complete(out_dir)) {
        progress.info(out_dir.string() + ": the run is complete, nothing to resume");
        return 0;
      }
      resume = femdem::couple::read_latest_checkpoint(out_dir);
      if (!resume)
        throw std::runtime_error(
            out_dir.string() +
            ": no checkpoint (checkpoints/manifest.txt) to resume from (the run stopped before "
            "its first checkpoint); start afresh with: femdem run " +
            (args.has("--scene") ? "--scene " + args.get("--scene") : std::string("--scene S")) +
            " --out " + out_dir.string() + " --overwrite");
      const std::string scene_path = args.has("--scene")
                                         ? std::filesystem::absolute(args.get("--scene")).string()
                                         : resume->scene_path;
      const std::string text =
          scene_path.empty() ? std::string(kDefaultScene) : read_text(scene_path);
      if (text != resume->scene_text && args.has_flag("--scene-changed"))
        progress.info("restart with a changed scene (--scene-changed)");
      else if (text != resume->scene_text)
        throw std::runtime_error(
            (scene_path.empty() ? std::string("the embedded default scene") : scene_path) +
            ": differs from the scene the checkpoint in " + out_dir.string() +
            " was written with (a restart needs the same scene, or --scene-changed)");
      if (!scene_path.empty()) scene_file = scene_path;
    }
    if (scene_file.empty() && args.has("--scene")) {
      scene_file = args.get("--scene");
    } else if (scene_file.empty()) {
      default_scene = write_default_scene();
      scene_file = default_scene;
      progress.info(std::string("no --scene: running the embedded default scene (") +
                    kDefaultSceneName + ")");
    }
    femdem::couple::BiaxialScene scene = femdem::couple::load_biaxial_scene(scene_file);
    femdem::couple::RunControl control;
    control.checkpoints = true;
    {
      const long long every = args.integer("--checkpoint-every", 0, 1000000);
      control.checkpoint_every = static_cast<int>(every);
    }
    control.scene_path =
        default_scene.empty() ? std::filesystem::absolute(scene_file).string() : "";
    control.scene_text = default_scene.empty() ? read_text(scene_file) : std::string(kDefaultScene);
    control.resume = std::move(resume);
    if (!default_scene.empty()) std::filesystem::remove(default_scene);
    if (args.has("--threads")) {
      const long long t = args.integer("--threads", 0, 1024);
      scene.threads = static_cast<int>(t);
    }
    std::optional<femdem::couple::FileExchangeOptions> files;
    if (args.has("--exchange")) {
      files.emplace();
      files->directory = args.get("--exchange");
      const long long parts = args.integer("--parts", 1, 100000);
      files->parts = static_cast<int>(parts);
      if (args.has("--launch") && args.has("--servers"))
        args.usage_error("--launch and --servers are alternatives: use one");
      if (args.has("--launch")) files->launch = args.get("--launch");
      if (args.has("--servers"))
        files->servers = std::make_shared<femdem::couple::RevServers>(
            args.get("--servers"), files->directory, files->parts);
      files->wait_seconds = args.number("--wait-s");
    } else if (args.has("--launch") || args.has("--servers")) {
      args.usage_error(std::string(args.has("--launch") ? "--launch" : "--servers") +
                       " needs --exchange");
    }
    femdem::couple::Placement placement;
    placement.files = files ? &*files : nullptr;
#ifdef FEMDEM_WITH_MPI
    if (mpi.active) {
      if (files) args.usage_error("--exchange and mpirun are alternatives: use one");
      placement.write_outputs = mpi.rank == 0;
      placement.make_exchange = [](const std::string&) {
        return std::make_shared<femdem::couple::MpiExchange>(MPI_COMM_WORLD);
      };
      if (mpi.rank == 0)
        progress.info("MPI: " + std::to_string(mpi.size) + " ranks share the Gauss points");
    }
#endif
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
    placement.point_progress = [&](std::size_t done, std::size_t total) {
      progress.points_in_iteration(static_cast<long long>(done), static_cast<long long>(total));
    };
    std::signal(SIGTERM, on_stop_signal);
    std::signal(SIGINT, on_stop_signal);
    control.stop_requested = [&] {
      int stop = stop_signal != 0;
#ifdef FEMDEM_WITH_MPI
      // mpirun forwards the signal to every rank, but not at the same instant: the ranks agree
      // at each poll (they all poll at the same iterations) so that they stop together.
      if (mpi.active) MPI_Allreduce(MPI_IN_PLACE, &stop, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
#endif
      return stop != 0;
    };
    femdem::couple::BiaxialSummary summary;
    try {
      summary = femdem::couple::run_biaxial(scene, out_dir, log, placement, control);
    } catch (const femdem::couple::RunInterrupted& stopped) {
      progress.finish();
      const int signal = stop_signal != 0 ? int(stop_signal) : SIGTERM;
      std::cerr << "femdem run: " << (signal == SIGINT ? "SIGINT" : "SIGTERM") << ": "
                << stopped.what() << "; continue with: femdem run --resume " << out_dir.string()
                << "\n";
      return 128 + signal;
    } catch (const femdem::fem::DivergenceError& divergence) {
      progress.finish();
      const std::string what = divergence.what();
      std::cerr << "femdem run: " << what.substr(0, what.find(';')) << "\nfemdem run: diagnosis in "
                << (out_dir / "diagnosis.txt").string() << "; the last converged increment is in "
                << (out_dir / "checkpoints").string()
                << " (change the scene, then femdem run --resume " << out_dir.string()
                << " --scene-changed)\n";
      return 1;
    }
    progress.finish();
#ifdef FEMDEM_WITH_MPI
    if (!placement.write_outputs) return 0;  // rank 0 reports
#endif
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
