// fem-run: runs a libfem scene (YAML) and writes results.h5, results.xdmf and history.csv;
// checkpoints let a stopped or killed run continue (--resume) as if never interrupted.
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <string>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

// tools/common (quoted include relative to this file: the folder's CMakeLists adds no path).
#include "../common/cli.hpp"
#include "../common/output_guard.hpp"
#include "femdem/fem/results.hpp"
#include "femdem/fem/scene.hpp"
#include "femdem/fem/solver_checkpoint.hpp"

namespace {

using namespace femdem::fem;

// SIGTERM / SIGINT: the handler only sets the flag; the run checkpoints the next converged
// increment and exits 128 + signal.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void on_stop_signal(int signal) {
  stop_signal = signal;
}
struct Stopped {
  int increment;
};

// Test hook (tests/tools-output): FEMDEM_TEST_SIGNAL_AFTER="N:TERM", "N:KILL" or "N:STOP" sends
// this process that signal once increment N is written: a deterministic moment to stop, die or
// pause (a second run then meets the first one's lock).
void maybe_signal(int increment) {
  const char* hook = std::getenv("FEMDEM_TEST_SIGNAL_AFTER");
  if (!hook || std::atoi(hook) != increment) return;
  const char* colon = std::strchr(hook, ':');
  const std::string what = colon ? colon + 1 : "TERM";
  std::raise(what == "KILL" ? SIGKILL : what == "STOP" ? SIGSTOP : SIGTERM);
}

// What a fem-run folder holds (refused without --overwrite).
const std::vector<std::string> kResults = {"results.h5", "results.xdmf",  "history.csv",
                                           "increments", "diagnosis.txt", "checkpoint.txt"};

std::filesystem::path checkpoint_of(const std::filesystem::path& out) {
  return out / "checkpoint.txt";
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Nothing to resume from: say why, and how to start again.
int no_checkpoint(const std::filesystem::path& out, const std::string& scene) {
  const std::string again = "; start afresh with: fem-run --scene " +
                            (scene.empty() ? std::string("S") : scene) + " --out " + out.string() +
                            " --overwrite";
  if (std::filesystem::exists(out / "results.h5") && !std::filesystem::exists(out / "increments")) {
    if (!std::filesystem::exists(out / "diagnosis.txt")) {
      std::cerr << "fem-run: " << out.string() << ": the run is complete, nothing to resume\n";
      return 0;
    }
    std::cerr << "fem-run: " << out.string()
              << ": the run ended on a solver failure (diagnosis.txt), no checkpoint to resume "
                 "from"
              << again << "\n";
    return 1;
  }
  std::cerr << "fem-run: " << out.string() << ": no checkpoint (checkpoint.txt) to resume from"
            << " (the run stopped before its first checkpoint)" << again << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "fem-run",
      "Runs a quasi-static plane-strain FEM scene (format: docs/fem-scene.md) and writes\n"
      "  OUT/results.h5     nodal displacement per increment, Gauss-point stress, strain\n"
      "                     invariants and law fields (HDF5)\n"
      "  OUT/results.xdmf   XDMF 3 time series for ParaView (cell averages of Gauss data)\n"
      "  OUT/history.csv    increment, time, newton_iterations, then <group>_fx, _fy\n"
      "                     (reaction) and <group>_ux, _uy (mean displacement) per loaded group\n"
      "  OUT/checkpoint.txt while it runs: the last checkpoint (--checkpoint-every, SIGTERM)\n"
      "Files are written under a .tmp name and renamed once complete; results.h5 is gathered\n"
      "once the run has completed. A folder holding results of an earlier run is refused unless\n"
      "--overwrite is given; the folder is locked (OUT/.lock) while the run lasts: a second run\n"
      "into it stops at once ('OUT: in use by another run (pid N)', exit 1). SIGTERM/SIGINT:\n"
      "a checkpoint after the increment under way, exit 128 + signal; --resume OUT continues\n"
      "the run bit for bit. Progress (increment, Newton iteration, residual, time left) goes to\n"
      "stderr.\n"
      "Exit status (as every femdem tool): 0 success, 1 runtime error (a scene or mesh error or\n"
      "a refused output: no files; or a solver failure: the files hold the converged increments\n"
      "and OUT/diagnosis.txt says why), 2 usage error, 128 + signal when stopped by\n"
      "SIGTERM/SIGINT.");
  args.option("--scene", "scene.yaml", "the scene (required, except with --resume)");
  args.option("--out", "folder", "output folder (required, except with --resume)");
  args.flag("--overwrite", "replace the results of an earlier run in --out (refused without it)");
  args.option("--resume", "folder",
              "continue the run in this folder from its checkpoint (the same scene; "
              "docs/restart.md)");
  args.option("--checkpoint-every", "N",
              "write OUT/checkpoint.txt every N increments (0: only on SIGTERM/SIGINT)", "10");
  args.exit_codes(
      "exit codes: 0 success, 1 runtime failure (message on stderr), 2 usage error, 128 + signal "
      "when stopped by SIGTERM/SIGINT (a checkpoint written: --resume continues)");
  args.logging_options();
  args.parse(argc, argv);
  femdem::cli::Progress progress("fem-run", args.log_level());
  const bool resuming = args.has("--resume");
  if (resuming && args.has_flag("--overwrite"))
    args.usage_error("--resume continues a run, --overwrite starts one afresh: use one");
  if (resuming && args.has("--out")) args.usage_error("--resume names the folder: give no --out");
  const std::filesystem::path out = resuming ? args.get("--resume") : args.required("--out");
  if (!resuming) args.required("--scene");
  const int every = static_cast<int>(args.integer("--checkpoint-every", 0, 1000000));

  femdem::cli::OutputLock lock;
  std::optional<SolverCheckpoint> checkpoint;
  std::string scene_file = args.get("--scene");
  Scene scene;
  Mesh mesh;
  try {
    // The folder checked and locked before anything in it is read or written.
    if (resuming && !std::filesystem::is_directory(out))
      throw std::runtime_error(out.string() + ": no such folder to resume");
    const bool created =
        femdem::cli::check_output_folder(out, kResults, resuming || args.has_flag("--overwrite"));
    lock = femdem::cli::lock_folder(out, created);
    femdem::cli::check_output_folder(out, kResults, resuming || args.has_flag("--overwrite"));
    if (resuming) {
      checkpoint = read_solver_checkpoint(checkpoint_of(out));
      if (!checkpoint) return no_checkpoint(out, scene_file);
      if (scene_file.empty()) scene_file = checkpoint->scene_path;
      if (read_text(scene_file) != checkpoint->scene_text)
        throw std::runtime_error(scene_file + ": differs from the scene the checkpoint in " +
                                 out.string() +
                                 " was written with (a restart needs the same scene)");
    }
    scene = load_scene(scene_file);
    mesh = scene.build_mesh();
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  // The scene's own per-iteration log (newton: {log: true}) stays on stdout, as before.
  if (scene.log_iterations && progress.enabled(femdem::cli::LogLevel::info))
    scene.newton.log = &std::cout;
  scene.newton.on_iteration = [&](const IterationReport& ir) {
    progress.iteration(ir.iteration, ir.residual_norm, ir.reference_force);
  };
  std::unique_ptr<StaticSolver> solver;
  std::unique_ptr<ResultsWriter> writer;
  std::size_t first_stage = 0;
  try {
    solver = std::make_unique<StaticSolver>(mesh, scene.kinematics, scene.make_materials(),
                                            scene.newton);
    if (checkpoint) {
      first_stage = static_cast<std::size_t>(checkpoint->stage);
      if (first_stage >= scene.stages.size() ||
          scene.stages[first_stage].name != checkpoint->state.stage_name)
        throw std::runtime_error(checkpoint_of(out).string() + ": its stage '" +
                                 checkpoint->state.stage_name + "' is not stage " +
                                 std::to_string(first_stage + 1) + " of " + scene_file);
      solver->set_state(checkpoint->state);
    } else {
      // A fresh run: what an earlier run left that the new one does not rewrite goes.
      std::filesystem::remove(out / "diagnosis.txt");
      std::filesystem::remove(checkpoint_of(out));
    }
    writer = std::make_unique<ResultsWriter>(out, *solver, scene.loaded_groups(),
                                             checkpoint ? checkpoint->state.increments : -1);
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  {
    std::ostringstream line;
    line << mesh.source << ": " << mesh.nodes.size() << " nodes, " << mesh.elements.size()
         << " elements, " << mesh.point_count() << " Gauss points, "
         << (scene.kinematics == Kinematics::large ? "large" : "small") << " strain, Newton "
         << to_string(scene.newton.strategy);
    if (checkpoint)
      line << "; resumed after increment " << checkpoint->state.increments
           << " (t = " << checkpoint->state.time << ")";
    progress.info(line.str());
  }
  // Work is measured in load time (it runs on from stage to stage): increments are cut and
  // grown by the solver, so their count is no measure of the work left.
  double duration = 0.0;
  for (const auto& stage : scene.stages) duration += stage.duration;
  progress.set_total(duration, "time");
  progress.set_points(static_cast<long long>(mesh.point_count()));
  const std::string scene_text = read_text(scene_file);
  const std::string scene_path = std::filesystem::absolute(scene_file).string();
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
  int status = 0;
  try {
    for (std::size_t k = first_stage; k < scene.stages.size(); ++k) {
      const Stage& stage = scene.stages[k];
      progress.info("stage '" + stage.name + "'");
      solver->run_stage(stage, [&](const IncrementReport& r) {
        writer->write_increment(*solver, r, r.increment % scene.output_every == 0);
        std::ostringstream line;
        line << "increment " << r.increment << "  t = " << r.time << "  iterations " << r.iterations
             << (r.cuts ? "  (after " + std::to_string(r.cuts) + " cuts)" : "");
        progress.step_done(r.time, line.str(), r.increment);
        maybe_signal(r.increment);
        // After the increment's row and fields: a restart from here rewrites nothing it keeps.
        if (stop_signal != 0 || (every > 0 && r.increment % every == 0))
          write_solver_checkpoint(checkpoint_of(out),
                                  {solver->state(), static_cast<int>(k), scene_text, scene_path});
        if (stop_signal != 0) throw Stopped{r.increment};
      });
    }
  } catch (const Stopped& stopped) {
    // The increment files stay (no results.h5 yet): --resume gathers them at its end.
    progress.finish();
    std::cerr << "fem-run: " << (stop_signal == SIGINT ? "SIGINT" : "SIGTERM")
              << ": stopped after increment " << stopped.increment << " (checkpoint "
              << checkpoint_of(out).string() << "); continue with: fem-run --resume "
              << out.string() << "\n";
    return 128 + int(stop_signal);
  } catch (const DivergenceError& e) {
    // The full diagnosis to a file; on stderr what happened and, last, what to change first.
    progress.finish();
    const std::string what = e.what();
    const std::filesystem::path diagnosis = out / "diagnosis.txt";
    try {
      write_text_atomically(diagnosis, format_diagnosis(e.diagnosis()));
    } catch (const std::exception& write_error) {
      std::cerr << "fem-run: " << write_error.what() << "\n";
    }
    std::cerr << "fem-run: " << what.substr(0, what.find(';')) << "\nfem-run: diagnosis in "
              << diagnosis.string()
              << "\nfem-run: what to change: " << divergence_advice(e.diagnosis()).front() << "\n";
    status = 1;  // a solver failure (docs/fem-scene.md): the converged increments are kept
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "fem-run: " << e.what() << "\n";
    status = 1;  // a solver failure (docs/fem-scene.md): the converged increments are kept
  }
  try {
    writer->finish();
    // results.h5 holds every increment now: the checkpoint has nothing left to continue.
    std::filesystem::remove(checkpoint_of(out));
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  if (status == 0) progress.info("wrote " + out.string());
  return status;
}
