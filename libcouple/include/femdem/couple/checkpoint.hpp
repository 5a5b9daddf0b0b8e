#pragma once
// Checkpoints of a FEM x DEM run (docs/restart.md): everything the rest of the run depends on,
// in one HDF5 file per checkpoint, OUT/checkpoints/NNNNNN.h5, and a small text manifest
// OUT/checkpoints/manifest.txt naming the latest complete one.
//
// Write order, so that a kill or a full disk at any moment leaves a usable checkpoint: the HDF5
// file (built in memory) under a temporary name, fsync, rename; then the manifest the same way;
// then the checkpoints older than the previous one are removed. A reader trusts the manifest,
// and falls back to the previous checkpoint when the one it names is unreadable.
#include <filesystem>
#include <optional>
#include <string>

#include "femdem/fem/solver.hpp"

namespace femdem::couple {

struct Checkpoint {
  fem::SolverState solver;  ///< the solver, every REV state, the stage progress
  /// The scene as text, and where it was read from (empty: the embedded default scene): a
  /// restart refuses a scene that changed since.
  std::string scene_text;
  std::string scene_path;
  // What the driver accumulated over the increments so far.
  double peak_q_over_s2 = 0.0, eps11_at_peak = 0.0;
  int newton_iterations = 0;
  /// law.secant_tangent: before_peak has switched the secant off (written as an attribute;
  /// absent in older checkpoints: false).
  bool secant_off = false;
  double wall_s = 0.0;  ///< run time so far (the restarted run's wall_s continues from it)
};

/// Writes `checkpoint` as OUT/checkpoints/<increment>.h5 and points the manifest to it; keeps
/// the previous checkpoint, removes older ones. Throws std::runtime_error naming the file and
/// the cause ("cannot write: No space left on device"); the previous checkpoint and the
/// manifest are then as they were.
void write_checkpoint(const std::filesystem::path& out_dir, const Checkpoint& checkpoint);

/// The checkpoint named by OUT/checkpoints/manifest.txt; nullopt if there is no manifest.
/// When that checkpoint is unreadable (truncated, of another format or version, inconsistent),
/// the previous one is read instead: a warning on stderr names both files and the cause (the
/// next write_checkpoint keeps the one used, removes the damaged one). Throws std::runtime_error
/// naming the file(s) when the manifest, or the latest checkpoint and the one before it, are
/// unreadable.
std::optional<Checkpoint> read_latest_checkpoint(const std::filesystem::path& out_dir);

/// Marks the run complete in the manifest (a restart then has nothing to do).
void mark_run_complete(const std::filesystem::path& out_dir);
bool run_complete(const std::filesystem::path& out_dir);

/// The checkpoint file format's name and version (attributes `format`, `version`).
inline constexpr const char* kCheckpointFormat = "femdem-checkpoint";
inline constexpr int kCheckpointVersion = 1;

}  // namespace femdem::couple
