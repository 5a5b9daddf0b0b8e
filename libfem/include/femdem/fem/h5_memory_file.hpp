#pragma once
// An HDF5 file built in memory (HDF5's core driver, no backing store) and put on disk whole by
// write_file_atomically. HDF5 itself never writes to the disk: a failed H5Fclose on a full disk
// leaves HDF5 1.10 with a half-destroyed file that its exit handler closes again (a segfault at
// exit), and its write errors carry no cause. Here every disk write is ours and checked.
#include <cstdint>
#include <filesystem>
#include <string>

namespace femdem::fem {

class H5MemoryFile {
 public:
  /// An empty file; throws Error if HDF5 cannot make one.
  H5MemoryFile();
  ~H5MemoryFile();
  H5MemoryFile(const H5MemoryFile&) = delete;
  H5MemoryFile& operator=(const H5MemoryFile&) = delete;
  /// The file's HDF5 id (an hid_t) for H5Gcreate2, H5Dcreate2, ... while it is open.
  std::int64_t id() const { return id_; }
  /// Closes the file and returns its bytes (flushed: a complete HDF5 file).
  std::string close_to_image();
  /// close_to_image() written as `path` by write_file_atomically (`temporary` empty: PATH.tmp).
  void commit(const std::filesystem::path& path, const std::filesystem::path& temporary = {});

 private:
  std::int64_t id_ = -1;
};

}  // namespace femdem::fem
