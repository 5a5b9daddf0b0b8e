// sg-run: fem-run with the regularizations of libcouple. It runs a libfem scene (YAML,
// docs/fem-scene.md) whose `regularization` key may ask for the second-gradient element
// (docs/second-gradient.md), and writes what fem-run writes.
#include <iostream>

#include "femdem/couple/second_gradient.hpp"
#include "femdem/fem/results.hpp"
#include "femdem/fem/scene.hpp"

namespace {

const char* kUsage = R"(usage: sg-run --scene SCENE.yaml --out FOLDER [--quiet]

Runs a quasi-static plane-strain FEM scene (format: docs/fem-scene.md), with the
`regularization` of the scene (none, or {type: second_gradient, D: value}: the local
second-gradient mixed element of docs/second-gradient.md), and writes
  FOLDER/results.h5, FOLDER/results.xdmf, FOLDER/history.csv   as fem-run does.
Exit status: 0 on success, 1 on a scene, mesh or solver error, 2 on a usage error.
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
      std::cerr << "sg-run: unknown argument '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (scene_file.empty() || out.empty()) {
    std::cerr << "sg-run: --scene and --out are required\n" << kUsage;
    return 2;
  }
  using namespace femdem::fem;
  Scene scene;
  Mesh mesh;
  std::unique_ptr<StaticSolver> solver;
  try {
    scene = load_scene(scene_file);
    mesh = scene.build_mesh();
    if (scene.log_iterations && !quiet) scene.newton.log = &std::cout;
    solver = std::make_unique<StaticSolver>(
        mesh, scene.kinematics, scene.make_materials(true), scene.newton,
        femdem::couple::make_regularization(scene.regularization));
  } catch (const std::exception& e) {
    std::cerr << "sg-run: " << e.what() << "\n";
    return 1;
  }
  if (!quiet)
    std::cout << "sg-run: " << mesh.source << ": " << mesh.nodes.size() << " nodes, "
              << mesh.elements.size() << " elements, " << solver->solution().size()
              << " unknowns, regularization " << scene.regularization.type
              << (scene.regularization.enabled() ? " D = " + std::to_string(scene.regularization.D)
                                                 : std::string())
              << "\n";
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
    std::cerr << "sg-run: " << e.what() << "\n";
    status = 1;
  }
  writer.finish();
  if (status == 0 && !quiet) std::cout << "sg-run: wrote " << out << "\n";
  return status;
}
