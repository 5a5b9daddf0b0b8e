#pragma once
// fem-run's checkpoints (docs/restart.md): a SolverState and the scene it was taken with, in one
// text file whose numbers are hexadecimal floating point, so that a restart reads back every bit.
// Written with write_text_atomically (temporary name, fsync, rename): a kill at any moment leaves
// the previous checkpoint or the new one, never a part of one.
#include <filesystem>
#include <optional>
#include <string>

#include "femdem/fem/solver.hpp"

namespace femdem::fem {

struct SolverCheckpoint {
  SolverState state;
  int stage = 0;           ///< index in the scene's stages of the stage the state was taken in
  std::string scene_text;  ///< the scene file as read: a restart refuses a changed scene
  std::string scene_path;  ///< absolute path of the scene file
};

/// The file's first line (format and version).
inline constexpr const char* kSolverCheckpointFormat = "femdem-fem-checkpoint 1";

/// Writes `checkpoint` to `path` atomically; throws Error naming the file.
void write_solver_checkpoint(const std::filesystem::path& path, const SolverCheckpoint& checkpoint);
/// Reads a checkpoint written by write_solver_checkpoint; nullopt if `path` does not exist.
/// Throws Error naming the file and the entry on a truncated or foreign file.
std::optional<SolverCheckpoint> read_solver_checkpoint(const std::filesystem::path& path);

}  // namespace femdem::fem
