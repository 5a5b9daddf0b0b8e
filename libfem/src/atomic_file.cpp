#include "femdem/fem/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "femdem/fem/types.hpp"

namespace femdem::fem {

namespace {

Error write_error(const std::filesystem::path& path, int cause) {
  return Error(path.string() + ": cannot write: " + std::strerror(cause));
}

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

// The rename made durable (best effort: some file systems refuse a folder's fsync, and the new
// file is complete under its name either way).
void sync_folder_of(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

void sync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw write_error(path, errno);
  const int status = ::fsync(fd);
  const int cause = errno;
  ::close(fd);
  if (status != 0) throw write_error(path, cause);
}

void write_file_atomically(const std::filesystem::path& path, std::string_view bytes,
                           const std::filesystem::path& temporary_name) {
  const std::filesystem::path temporary =
      temporary_name.empty() ? std::filesystem::path(path.string() + ".tmp") : temporary_name;
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) throw write_error(path, errno);
  int cause = 0;
  if (!write_all(fd, bytes) || ::fsync(fd) != 0) cause = errno;
  if (::close(fd) != 0 && cause == 0) cause = errno;
  if (cause == 0 && std::rename(temporary.c_str(), path.c_str()) != 0) {
    cause = errno;
    ::unlink(temporary.c_str());
    throw Error(path.string() + ": cannot rename " + temporary.string() +
                " into place: " + std::strerror(cause));
  }
  if (cause != 0) {
    ::unlink(temporary.c_str());
    throw write_error(path, cause);
  }
  sync_folder_of(path);
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text) {
  write_file_atomically(path, text);
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::open(const std::filesystem::path& path) {
  if (fd_ >= 0) close();
  path_ = path;
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (fd_ < 0) throw Error(path.string() + ": cannot open for appending: " + std::strerror(errno));
  size_ = ::lseek(fd_, 0, SEEK_END);
  if (size_ < 0) {
    const int cause = errno;
    ::close(fd_);
    fd_ = -1;
    throw Error(path.string() + ": cannot open for appending: " + std::strerror(cause));
  }
}

void AppendFile::append(std::string_view text) {
  if (fd_ < 0) throw Error(path_.string() + ": not open for appending");
  if (write_all(fd_, text)) {
    size_ += static_cast<off_t>(text.size());
    return;
  }
  const int cause = errno;
  // Part of the piece may be on disk: cut it off (shrinking needs no space), so the file ends
  // with its last complete row, as a reader or a restart expects.
  [[maybe_unused]] const int cut = ::ftruncate(fd_, size_);
  throw write_error(path_, cause);
}

void AppendFile::sync() {
  if (fd_ >= 0 && ::fsync(fd_) != 0) throw write_error(path_, errno);
}

void AppendFile::close() {
  if (fd_ < 0) return;
  const int status = ::fsync(fd_);
  int cause = errno;
  if (::close(fd_) != 0 && status == 0) {
    cause = errno;
    fd_ = -1;
    throw write_error(path_, cause);
  }
  fd_ = -1;
  if (status != 0) throw write_error(path_, cause);
}

}  // namespace femdem::fem
