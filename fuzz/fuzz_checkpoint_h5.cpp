// Fuzz target: the checkpoint reader of `femdem run --resume` (couple::read_latest_checkpoint)
// and the restore of what it returns into a solver (StaticSolver::set_state, which checks the
// sizes and hands every REV state to RevMaterial::load_state), on mutations of a valid
// checkpoint (fuzz_h5_mutation.hpp), or of its manifest. The valid checkpoint is that of a
// one-element FEM x DEM model with 20-grain REVs after one increment.
#include <cstdint>
#include <fstream>

#include "femdem/couple/checkpoint.hpp"
#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/fem/mesh.hpp"
#include "fuzz_h5_mutation.hpp"
#include "fuzz_input.hpp"

namespace {
using namespace femdem;

struct Model {
  fem::Mesh mesh = fem::make_rectangle_mesh({0.05, 0.1, 1, 1, fem::ElementType::Q8, {}});
  std::unique_ptr<fem::StaticSolver> solver;
  explicit Model(const dem::RevState& rev) {
    couple::RevLawOptions law;
    law.inertial_number = 1e-2;
    law.max_relax_steps = 50;
    law.tangent = couple::TangentKind::elastic;
    law.threads = 1;
    fem::NewtonOptions newton;
    // Any residual passes: the base increment converges at its first iteration whatever the
    // small REV does (the content of the state matters here, not its accuracy).
    newton.residual_tolerance = 10.0;
    solver = std::make_unique<fem::StaticSolver>(
        mesh, fem::Kinematics::large,
        std::vector<fem::MaterialAssignment>{
            {"domain", std::make_shared<couple::RevMaterial>(std::vector{rev}, law)}},
        newton);
  }
};

const dem::RevState& rev() {
  static const dem::RevState state = [] {
    dem::RevConfig config;
    config.n_grains = 20;
    config.seed = 3;
    return dem::prepare_rev(config);
  }();
  return state;
}

// A run folder holding the checkpoint of one increment; returns the checkpoint file.
std::filesystem::path base_checkpoint() {
  static const std::filesystem::path path = [] {
    const auto run = fuzz::scratch() / "base-run";
    Model model(rev());
    fem::Stage stage;
    stage.name = "biaxial";
    stage.increments = 4;
    fem::ImposedDisplacement bottom{"bottom", {}}, top{"top", {}};
    bottom.component[1].active = true;
    top.component[1].active = true;
    top.component[1].total = -1e-4;
    stage.displacements = {bottom, top};
    struct Stop {};
    try {
      model.solver->run_stage(stage, [&](const fem::IncrementReport&) {
        couple::Checkpoint c;
        c.solver = model.solver->state();
        c.scene_text = "geometry: {nx: 1, ny: 1}\n";
        couple::write_checkpoint(run, c);
        throw Stop{};
      });
    } catch (const Stop&) {
    }
    return run / "checkpoints" / "000001.h5";
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const auto base = base_checkpoint();
  const auto run = fuzz::scratch() / "run";
  std::filesystem::create_directories(run / "checkpoints");
  const bool manifest_only = in.ConsumeIntegralInRange(0, 7) == 0;
  std::filesystem::copy_file(base.parent_path() / "manifest.txt",
                             run / "checkpoints" / "manifest.txt",
                             std::filesystem::copy_options::overwrite_existing);
  if (manifest_only) {  // the manifest from the input's bytes, the checkpoint intact
    std::filesystem::copy_file(base, run / "checkpoints" / "000001.h5",
                               std::filesystem::copy_options::overwrite_existing);
    const std::string text = in.ConsumeRemainingBytesAsString();
    std::ofstream(run / "checkpoints" / "manifest.txt", std::ios::binary) << text;
  } else {
    fuzz::mutate_h5(base, run / "checkpoints" / "000001.h5", in);
  }
  try {
    const std::optional<couple::Checkpoint> checkpoint = couple::read_latest_checkpoint(run);
    if (checkpoint) {
      Model model(rev());
      model.solver->set_state(checkpoint->solver);
    }
  } catch (const std::exception& e) {
    fuzz::require_message(e);
  }
  return 0;
}
