#pragma once
// Checked file writes of libfem's outputs: a whole file is written under a temporary name
// (PATH.tmp), flushed to disk (fsync) and renamed, so that PATH is always either the previous
// file or the complete new one; a CSV grows by whole rows (AppendFile). Every failure (a full
// disk, a file size limit) throws fem::Error "PATH: cannot write: CAUSE" and loses nothing.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace femdem::fem {

/// fsync of a file (Error naming it and the cause if that fails).
void sync_file(const std::filesystem::path& path);
/// Writes `bytes` to `temporary` (empty: PATH.tmp), fsyncs, renames it to `path`. On failure the
/// temporary is removed and an existing `path` is left as it was.
void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           const std::filesystem::path& temporary = {});
/// The same for text.
void write_text_atomically(const std::filesystem::path& path, const std::string& text);

/// A file appended to one piece (a CSV row) at a time, each piece whole or not at all: a failed
/// write truncates the file back to its size before it, then throws Error naming the file and
/// the cause.
class AppendFile {
 public:
  AppendFile() = default;
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  /// Opens an existing file for appending (Error naming it if it cannot).
  void open(const std::filesystem::path& path);
  bool is_open() const { return fd_ >= 0; }
  void append(std::string_view text);
  /// fsync: the rows appended so far survive a crash of the machine.
  void sync();
  /// sync() and close, checked.
  void close();

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  off_t size_ = 0;
};

}  // namespace femdem::fem
