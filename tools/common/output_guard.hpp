#pragma once
// What every tool does before it writes anything (docs/tools.md, "Outputs"): each output path is
// checked writable, a folder's earlier results are refused without --overwrite, and the output (a
// folder's OUT/.lock, a file's FILE.lock) is locked for the run so that a second run into it
// stops at once.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace femdem::cli {

/// A refusal before anything was written: the tool prints it and exits 1.
class OutputRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
inline std::string errno_text() {
  return std::strerror(errno);
}

// Creates and removes a probe file in `folder`: the only test that also catches read-only
// mounts, /proc and full quotas as the later write would meet them.
inline void probe_folder(const std::filesystem::path& folder, const std::string& what) {
  const std::filesystem::path probe = folder / (".femdem-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0)
    throw OutputRefused(what + ": cannot write in " + folder.string() + ": " + errno_text());
  ::close(fd);
  ::unlink(probe.c_str());
}
}  // namespace detail

/// An output file: its folder exists and takes files, and the path is no folder. Nothing is
/// created. (A file output is written beside the earlier file and renamed over it once complete,
/// so an existing file is no refusal: it stays until its replacement is whole.)
inline void check_output_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  if (name.empty()) throw OutputRefused("an empty output file name");
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (std::filesystem::is_directory(status))
    throw OutputRefused(name + ": is a folder, expected an output file");
  if (std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw OutputRefused(name + ": exists and is not a regular file");
  std::filesystem::path folder = file.parent_path();
  if (folder.empty()) folder = ".";
  if (!std::filesystem::is_directory(folder, ec))
    throw OutputRefused(name + ": folder " + folder.string() + " does not exist");
  detail::probe_folder(folder, name);
}

/// An output folder: created if missing (with its parents), no regular file, takes files, and
/// without `overwrite` holds none of `results` (the names the tool writes there). Returns whether
/// it created the folder (lock_folder then removes it again if the run leaves it empty).
inline bool check_output_folder(const std::filesystem::path& folder,
                                const std::vector<std::string>& results, bool overwrite) {
  const std::string name = folder.string();
  if (name.empty()) throw OutputRefused("an empty output folder name");
  std::error_code ec;
  const auto status = std::filesystem::status(folder, ec);
  if (std::filesystem::exists(status) && !std::filesystem::is_directory(status))
    throw OutputRefused(name + ": exists and is not a folder (expected an output folder)");
  const bool created = !std::filesystem::exists(status);
  if (created) {
    std::filesystem::create_directories(folder, ec);
    if (ec) throw OutputRefused(name + ": cannot create the output folder: " + ec.message());
  }
  detail::probe_folder(folder, name);
  if (overwrite) return created;
  std::vector<std::string> found;
  for (const auto& r : results)
    if (std::filesystem::exists(folder / r, ec)) found.push_back(r);
  if (found.empty()) return created;
  std::string list;
  for (const auto& f : found) list += (list.empty() ? "" : ", ") + f;
  throw OutputRefused(name + ": holds the results of an earlier run (" + list +
                      "); give --overwrite to replace them, or another folder");
}

/// An exclusive lock held while the object lives: flock on `lock_file`, which holds the
/// owner's pid and is removed when the lock is released.
class OutputLock {
 public:
  OutputLock() = default;
  /// `what` names the output in the message ("OUT: in use by another run (pid N)").
  /// With `remove_empty_folder`, the lock's folder is removed on release if nothing else is in it
  /// (a run refused or failed before its first write leaves no trace of the folder it created).
  OutputLock(const std::filesystem::path& lock_file, const std::string& what,
             bool remove_empty_folder = false)
      : path_(lock_file), remove_empty_folder_(remove_empty_folder) {
    // Retry if the file we locked was unlinked meanwhile by the releasing owner.
    for (int attempt = 0; attempt < 100; ++attempt) {
      fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
      if (fd_ < 0)
        throw OutputRefused(what + ": cannot create the lock " + path_.string() + ": " +
                            detail::errno_text());
      if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int error = errno;
        const std::string owner = read_owner();
        ::close(fd_);
        fd_ = -1;
        if (error == EWOULDBLOCK)
          throw OutputRefused(what + ": in use by another run" +
                              (owner.empty() ? std::string() : " (pid " + owner + ")") +
                              "; wait for it to end, or choose another output");
        errno = error;
        throw OutputRefused(what + ": cannot lock " + path_.string() + ": " + detail::errno_text());
      }
      struct stat held {
      }, named{};
      if (::fstat(fd_, &held) == 0 && ::stat(path_.c_str(), &named) == 0 &&
          held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
        const std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
          // The pid is only for the message: a lock without it still excludes.
        }
        return;
      }
      ::close(fd_);
      fd_ = -1;
    }
    throw OutputRefused(what + ": cannot lock " + path_.string() + " (it keeps being replaced)");
  }
  OutputLock(OutputLock&& o) noexcept
      : path_(std::move(o.path_)), fd_(o.fd_), remove_empty_folder_(o.remove_empty_folder_) {
    o.fd_ = -1;
  }
  OutputLock& operator=(OutputLock&& o) noexcept {
    release();
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    remove_empty_folder_ = o.remove_empty_folder_;
    o.fd_ = -1;
    return *this;
  }
  ~OutputLock() { release(); }
  void release() {
    if (fd_ < 0) return;
    ::unlink(path_.c_str());  // while held: a waiting run then locks a fresh file
    ::close(fd_);
    fd_ = -1;
    if (remove_empty_folder_) ::rmdir(path_.parent_path().c_str());  // fails unless empty
  }

 private:
  std::string read_owner() const {
    char buffer[32] = {};
    const ssize_t n = ::pread(fd_, buffer, sizeof buffer - 1, 0);
    std::string text = n > 0 ? std::string(buffer, static_cast<std::size_t>(n)) : std::string();
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return text;
  }
  std::filesystem::path path_;
  int fd_ = -1;
  bool remove_empty_folder_ = false;
};

/// The lock of a folder output (OUT/.lock); `created`: the run made the folder (see OutputLock).
inline OutputLock lock_folder(const std::filesystem::path& folder, bool created = false) {
  return OutputLock(folder / ".lock", folder.string(), created);
}
/// The lock of a file output (FILE.lock, beside it).
inline OutputLock lock_file(const std::filesystem::path& file) {
  return OutputLock(file.string() + ".lock", file.string());
}

}  // namespace femdem::cli
