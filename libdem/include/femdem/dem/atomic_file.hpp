#pragma once
// Whole-file writes that never leave a half-written file under the final name: the bytes go to
// a temporary beside it (PATH.tmp.PID), are flushed to disk (fsync) and renamed into place.
#include <string>
#include <string_view>

namespace femdem::dem {

/// Writes `bytes` as `path`. Every step is checked (open, write, fsync, close, rename): on any
/// failure the temporary is removed, an existing `path` is left as it was, and DemError says
/// "PATH: cannot write: CAUSE" (e.g. "No space left on device", "File too large").
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace femdem::dem
