#pragma once
// Small private HDF5 helpers of libcouple's exchange files: RAII handles, 1D/2D double and
// uint64 datasets, scalar attributes, and the atomic write (built in memory, then written
// under a temporary name, fsynced, renamed: fem::H5MemoryFile).
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "femdem/fem/h5_memory_file.hpp"

namespace femdem::couple::h5 {

class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

/// A file opened for reading; throws std::runtime_error naming the path when it cannot be read.
/// `format` and `version` are checked against the file's attributes of the same names.
class Reader {
 public:
  Reader(const std::filesystem::path& path, const std::string& format, int version);
  double attribute(const char* name) const;
  /// The attribute, or `absent` when the file has none of that name (added in a later writer).
  double attribute_or(const char* name, double absent) const;
  bool has_attribute(const char* name) const;
  std::string string_attribute(const char* name) const;
  /// Dataset as a flat array; `columns` (if > 0) must match its second dimension.
  std::vector<double> doubles(const char* name, std::size_t rows, std::size_t columns) const;
  std::vector<std::uint64_t> uint64s(const char* name, std::size_t count) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  Handle file_;
};

/// A file built in memory and written by commit() under a temporary name, fsynced and renamed
/// (atomic for readers: an exchange file that exists is complete). Nothing reaches the disk
/// before commit(); a Writer destroyed without it leaves nothing behind. commit() throws
/// std::runtime_error "PATH: cannot write: CAUSE" and leaves an existing PATH as it was.
class Writer {
 public:
  Writer(const std::filesystem::path& path, const std::string& format, int version);
  void attribute(const char* name, double value);
  void string_attribute(const char* name, const std::string& value);
  void doubles(const char* name, std::span<const double> data, std::size_t rows,
               std::size_t columns);
  void uint64s(const char* name, const std::vector<std::uint64_t>& data);
  void commit();
  /// The file's bytes, closed (instead of commit(): the caller writes them).
  std::string close_to_image() { return file_.close_to_image(); }
  /// The temporary commit() writes: PATH.tmp.PID (two processes never share one).
  std::filesystem::path temporary() const;

 private:
  std::filesystem::path path_;
  fem::H5MemoryFile file_;
};

}  // namespace femdem::couple::h5
