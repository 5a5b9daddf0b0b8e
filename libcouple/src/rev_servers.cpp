// RevServers: the background command that runs the REV servers of a `femdem run --servers` run
// (docs/cosim.md, "REV servers"). POSIX: posix_spawn of /bin/sh -c COMMAND in its own process
// group, so that a command which does not end after the stop file can be ended as a whole.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <vector>

#include <chrono>
#include <stdexcept>
#include <thread>

#include "femdem/couple/file_exchange.hpp"
#include "femdem/fem/atomic_file.hpp"

extern char** environ;

namespace femdem::couple {

namespace {
std::string describe(int status) {
  if (WIFEXITED(status)) return "exit status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}
}  // namespace

RevServers::RevServers(std::string command, std::filesystem::path directory, int parts)
    : command_(substitute(substitute(std::move(command), "{exchange}", directory.string()),
                          "{parts}", std::to_string(parts))),
      directory_(std::move(directory)) {
  if (parts < 1) throw std::invalid_argument("REV servers: parts must be >= 1");
}

void RevServers::ensure_started() {
  if (pid_ > 0) return;
  // Leftovers of an earlier run in the same folder would stop the new servers at once or be
  // taken for their errors.
  std::filesystem::create_directories(directory_);
  for (const auto& entry : std::filesystem::directory_iterator(directory_)) {
    const std::string name = entry.path().filename().string();
    if (name == "stop" || name.rfind("error-part-", 0) == 0) std::filesystem::remove(entry.path());
  }
  // The run's session: the servers answer only requests of this session and end when the file
  // names another (a run killed without its servers, then started again in the same folder).
  session_ = std::to_string(getpid()) + "-" +
             std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  fem::write_text_atomically(directory_ / "session", session_ + "\n");  // checked
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  // The servers get none of this process's open files: an inherited descriptor of an HDF5 file
  // keeps HDF5's lock on it alive after this process closes it, and a server could then not
  // open a request (or this process its own results) again.
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  std::vector<int> open_descriptors;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd", ec)) {
    const int fd = std::atoi(entry.path().filename().c_str());
    if (fd > 2) open_descriptors.push_back(fd);
  }
  for (int fd : open_descriptors)
    if (fcntl(fd, F_GETFD) != -1) posix_spawn_file_actions_addclose(&files, fd);
  const char* argv[] = {"sh", "-c", command_.c_str(), nullptr};
  pid_t pid = -1;
  const int error =
      posix_spawn(&pid, "/bin/sh", &files, &attributes, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  if (error != 0)
    throw std::runtime_error("REV servers: cannot start /bin/sh -c '" + command_ + "'");
  pid_ = pid;
}

void RevServers::check_running() {
  if (pid_ <= 0) return;
  if (!ended_) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) != pid_) return;
    ended_ = true;
    status_ = status;
  }
  throw std::runtime_error("REV servers: the command ended (" + describe(status_) +
                           ") while the run waits for them: " + command_);
}

RevServers::~RevServers() {
  if (pid_ <= 0 || ended_) return;
  // The servers look for the stop file every millisecond between requests; a server busy with
  // an evaluation (a failed run stopping mid-request) finishes it first. Ended by a signal to
  // the group after a minute.
  try {
    fem::write_text_atomically(directory_ / "stop", "the FEM process ended\n");
  } catch (const std::exception&) {
    // No stop file (a full disk): the servers are ended by the signal below.
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int status = 0;
  while (waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(-pid_, SIGTERM);
      waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace femdem::couple
