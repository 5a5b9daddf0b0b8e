// fem-run: runs a libfem scene (YAML) and writes results.h5, results.xdmf and history.csv.
#include <filesystem>
#include <iostream>
#include <sstream>

// tools/common (quoted include relative to this file: the folder's CMakeLists adds no path).
#include "../common/cli.hpp"
#include "femdem/fem/results.hpp"
#include "femdem/fem/scene.hpp"

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "fem-run",
      "Runs a quasi-static plane-strain FEM scene (format: docs/fem-scene.md) and writes\n"
      "  OUT/results.h5     nodal displacement per increment, Gauss-point stress, strain\n"
      "                     invariants and law fields (HDF5)\n"
      "  OUT/results.xdmf   XDMF 3 time series for ParaView (cell averages of Gauss data)\n"
      "  OUT/history.csv    increment, time, newton_iterations, then <group>_fx, _fy\n"
      "                     (reaction) and <group>_ux, _uy (mean displacement) per loaded group\n"
      "Files are written under a .tmp name and renamed once the run has completed. Progress\n"
      "(increment, Newton iteration, residual, time left) goes to stderr.\n"
      "Exit status (as every femdem tool): 0 success, 1 runtime error (a scene or mesh error: no\n"
      "files; or a solver failure: the files hold the converged increments), 2 usage error.");
  args.option("--scene", "scene.yaml", "the scene (required)");
  args.option("--out", "folder", "output folder (required)");
  args.logging_options();
  args.parse(argc, argv);
  femdem::cli::Progress progress("fem-run", args.log_level());
  const std::string scene_file = args.required("--scene"), out = args.required("--out");

  using namespace femdem::fem;
  Scene scene;
  Mesh mesh;
  try {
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
  try {
    solver = std::make_unique<StaticSolver>(mesh, scene.kinematics, scene.make_materials(),
                                            scene.newton);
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
    progress.info(line.str());
  }
  // Work is measured in load time (it runs on from stage to stage): increments are cut and
  // grown by the solver, so their count is no measure of the work left.
  double duration = 0.0;
  for (const auto& stage : scene.stages) duration += stage.duration;
  progress.set_total(duration, "time");
  progress.set_points(static_cast<long long>(mesh.point_count()));
  std::unique_ptr<ResultsWriter> writer;
  try {  // a folder that cannot be written (a full disk, /proc/x): exit 1, not an abort
    writer = std::make_unique<ResultsWriter>(out, *solver, scene.loaded_groups());
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  int status = 0;
  try {
    for (const auto& stage : scene.stages) {
      progress.info("stage '" + stage.name + "'");
      solver->run_stage(stage, [&](const IncrementReport& r) {
        writer->write_increment(*solver, r, r.increment % scene.output_every == 0);
        std::ostringstream line;
        line << "increment " << r.increment << "  t = " << r.time << "  iterations " << r.iterations
             << (r.cuts ? "  (after " + std::to_string(r.cuts) + " cuts)" : "");
        progress.step_done(r.time, line.str(), r.increment);
      });
    }
  } catch (const DivergenceError& e) {
    // The full diagnosis to a file; on stderr what happened and, last, what to change first.
    progress.finish();
    const std::string what = e.what();
    const std::filesystem::path diagnosis = std::filesystem::path(out) / "diagnosis.txt";
    write_text_atomically(diagnosis, format_diagnosis(e.diagnosis()));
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
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  if (status == 0) progress.info("wrote " + out);
  return status;
}
