#include "femdem/dem/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "femdem/dem/error.hpp"

namespace femdem::dem {

namespace {

// Writes everything or fails with errno set (a short write is retried: the retry reports the
// cause, ENOSPC or EFBIG, where the first write only wrote less).
bool write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd, bytes.data(), bytes.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return false;
    if (n == 0) {
      errno = EIO;
      return false;
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return true;
}

// The rename made durable: fsync of the folder (best effort: some file systems refuse it, and
// the new file is complete under its name either way).
void sync_folder_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string folder = slash == std::string::npos ? "."
                             : slash == 0               ? "/"
                                                        : path.substr(0, slash);
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw DemError(path + ": cannot write: " + std::strerror(errno));
  const auto fail = [&](int cause) {
    ::unlink(temporary.c_str());
    return DemError(path + ": cannot write: " + std::strerror(cause));
  };
  if (!write_all(fd, bytes) || ::fsync(fd) != 0) {
    const int cause = errno;
    ::close(fd);
    throw fail(cause);
  }
  if (::close(fd) != 0) throw fail(errno);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int cause = errno;
    ::unlink(temporary.c_str());
    throw DemError(path + ": cannot rename " + temporary + " into place: " + std::strerror(cause));
  }
  sync_folder_of(path);
}

}  // namespace femdem::dem
