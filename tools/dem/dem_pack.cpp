// dem-pack: prepare a dense cohesive-frictional REV from a YAML configuration (docs/rev-config.md).
#include <chrono>
#include <cstdio>
#include <iostream>

#include "cli.hpp"
#include "output_guard.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_config.hpp"
#include "femdem/dem/rev_io.hpp"

int main(int argc, char** argv) {
  using namespace femdem::dem;
  femdem::cli::Arguments args("dem-pack",
                              "Prepare a periodic REV: random insertion, frictionless isotropic "
                              "compaction to sigma2,\nthen friction and cement on and "
                              "re-equilibration. The REV is bitwise reproducible from its seed.\n"
                              "--out is written beside an existing file and renamed over it once "
                              "complete; it is\nlocked (FILE.lock) while the run lasts: a second "
                              "run onto it stops at once, exit 1.");
  args.option("--config", "rev.yaml",
              "REV configuration (keys in docs/rev-config.md); "
              "without it the paper's defaults");
  args.option("--out", "rev.h5", "output REV state file");
  args.option("--seed", "n", "override the configuration's seed");
  args.option("--n-grains", "n", "override the configuration's n_grains");
  args.parse(argc, argv);
  try {
    RevConfig config = args.has("--config") ? load_rev_config(args.get("--config")) : RevConfig{};
    if (args.has("--seed")) config.seed = args.unsigned_integer("--seed");
    if (args.has("--n-grains"))
      config.n_grains = static_cast<int>(args.integer("--n-grains", 2, 1000000));
    validate(config, "command line");
    const std::string out = args.required("--out");
    femdem::cli::check_output_file(out);
    const femdem::cli::OutputLock lock = femdem::cli::lock_file(out);
    PreparationReport report;
    const RevState state = prepare_rev(config, &report);
    save_rev(out, state, to_yaml(config));
    std::printf("N=%d\n", config.n_grains);
    std::printf("packing_fraction=%.6f\n", report.packing_fraction);
    std::printf("coordination=%.4f\n", report.coordination);
    std::printf("coordination_without_rattlers=%.4f\n", report.coordination_without_rattlers);
    std::printf("pressure=%.6f\n", report.pressure);
    std::printf("stress_error=%.3g\n", report.stress_error);
    std::printf("bonds_at_switch_on=%llu\n", (unsigned long long)report.bonds_at_switch_on);
    std::printf("bonds_broken_in_equilibration=%llu\n",
                (unsigned long long)report.bonds_broken_in_equilibration);
    std::printf("bonds_at_reference=%llu\n", (unsigned long long)report.bonds_at_reference);
    std::printf("compaction_steps=%llu\nequilibration_steps=%llu\n",
                (unsigned long long)report.compaction_steps,
                (unsigned long long)report.equilibration_steps);
    std::printf("state_bytes=%zu\n", state.memory_bytes());
    std::printf("wall_s=%.3f\n", report.wall_seconds);
  } catch (const std::exception& e) {
    std::cerr << "dem-pack: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
