// fem-run: runs a libfem scene (YAML) and writes results.h5, results.xdmf and history.csv.
#include <cstring>
#include <iostream>

#include "femdem/fem/results.hpp"
#include "femdem/fem/scene.hpp"

namespace {

const char* kUsage = R"(usage: fem-run --scene SCENE.yaml --out FOLDER [--quiet]

Runs a quasi-static plane-strain FEM scene (format: docs/fem-scene.md) and writes
  FOLDER/results.h5     nodal displacement per increment, Gauss-point stress, strain
                        invariants and law fields (HDF5)
  FOLDER/results.xdmf   XDMF 3 time series for ParaView (cell averages of Gauss data)
  FOLDER/history.csv    increment, time, newton_iterations, then <group>_fx, _fy
                        (reaction) and <group>_ux, _uy (mean displacement) per loaded group
Files are written under a .tmp name and renamed once the run has completed.
Exit status: 0 on success, 1 on a scene or mesh error, 2 when the solver fails.
)";

}  // namespace

int main(int argc, char** argv) {
  std::string scene_file, out;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (a == "--scene" && i + 1 < argc) {
      scene_file = argv[++i];
    } else if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "--quiet") {
      quiet = true;
    } else {
      std::cerr << "fem-run: unknown argument '" << a << "'\n" << kUsage;
      return 1;
    }
  }
  if (scene_file.empty() || out.empty()) {
    std::cerr << "fem-run: --scene and --out are required\n" << kUsage;
    return 1;
  }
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
  if (scene.log_iterations && !quiet) scene.newton.log = &std::cout;
  std::unique_ptr<StaticSolver> solver;
  try {
    solver = std::make_unique<StaticSolver>(mesh, scene.kinematics, scene.make_materials(),
                                            scene.newton);
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    return 1;
  }
  if (!quiet)
    std::cout << "fem-run: " << mesh.source << ": " << mesh.nodes.size() << " nodes, "
              << mesh.elements.size() << " elements, " << mesh.point_count() << " Gauss points, "
              << (scene.kinematics == Kinematics::large ? "large" : "small") << " strain, Newton "
              << to_string(scene.newton.strategy) << "\n";
  ResultsWriter writer(out, *solver, scene.loaded_groups());
  int status = 0;
  try {
    for (const auto& stage : scene.stages) {
      if (!quiet) std::cout << "stage '" << stage.name << "'\n";
      solver->run_stage(stage, [&](const IncrementReport& r) {
        writer.write_increment(*solver, r, r.increment % scene.output_every == 0);
        if (!quiet)
          std::cout << "  increment " << r.increment << "  t = " << r.time << "  iterations "
                    << r.iterations
                    << (r.cuts ? "  (after " + std::to_string(r.cuts) + " cuts)" : "") << "\n";
      });
    }
  } catch (const std::exception& e) {
    std::cerr << "fem-run: " << e.what() << "\n";
    status = 2;
  }
  writer.finish();
  if (status == 0 && !quiet) std::cout << "fem-run: wrote " << out << "\n";
  return status;
}
