#include "femdem/fem/h5_memory_file.hpp"

#include <hdf5.h>

#include <atomic>

#include "femdem/fem/results.hpp"

namespace femdem::fem {

H5MemoryFile::H5MemoryFile() {
  // Each file its own name: HDF5 takes two open core files of one name for the same file.
  static std::atomic<long> count{0};
  const std::string name = "femdem-in-memory-" + std::to_string(++count) + ".h5";
  // HDF5's own error stack printing off: every failed call is reported by an Error.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t access = H5Pcreate(H5P_FILE_ACCESS);
  if (access < 0) throw Error("HDF5: cannot create a file access property list");
  if (H5Pset_fapl_core(access, 1 << 20, 0) >= 0)
    id_ = H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access);
  H5Pclose(access);
  if (id_ < 0) throw Error("HDF5: cannot create an in-memory file");
}

H5MemoryFile::~H5MemoryFile() {
  if (id_ >= 0) H5Fclose(id_);  // memory only: nothing to lose, nothing that can fail on disk
}

std::string H5MemoryFile::close_to_image() {
  if (id_ < 0) throw Error("HDF5: the in-memory file is already closed");
  // Flushed first: the image then holds the superblock as last written (end of file included).
  std::string image;
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) >= 0) {
    const ssize_t size = H5Fget_file_image(id_, nullptr, 0);
    if (size > 0) {
      image.resize(static_cast<std::size_t>(size));
      if (H5Fget_file_image(id_, image.data(), image.size()) != size) image.clear();
    }
  }
  const herr_t closed = H5Fclose(id_);
  id_ = -1;
  if (image.empty() || closed < 0) throw Error("HDF5: cannot get the in-memory file's image");
  return image;
}

void H5MemoryFile::commit(const std::filesystem::path& path,
                          const std::filesystem::path& temporary) {
  write_file_atomically(path, close_to_image(), temporary);
}

}  // namespace femdem::fem
