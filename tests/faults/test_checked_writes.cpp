// The checked write helpers under a file size limit (RLIMIT_FSIZE, SIGXFSZ ignored): a write past
// the limit fails with "File too large", names the file, keeps the previous bytes and leaves no
// temporary; a CSV row that does not fit is cut off again.
#include <sys/resource.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "femdem/dem/atomic_file.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/fem/atomic_file.hpp"
#include "femdem/fem/h5_memory_file.hpp"
#include "femdem/fem/types.hpp"

namespace fs = std::filesystem;

namespace {

// A file size limit for the scope of one test (the soft limit only: it can be lifted again).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    std::signal(SIGXFSZ, SIG_IGN);
    getrlimit(RLIMIT_FSIZE, &saved_);
    rlimit limit = saved_;
    limit.rlim_cur = bytes;
    setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() { setrlimit(RLIMIT_FSIZE, &saved_); }

 private:
  rlimit saved_{};
};

fs::path scratch(const std::string& name) {
  const fs::path folder = fs::temp_directory_path() / ("femdem-checked-writes-" + name);
  fs::remove_all(folder);
  fs::create_directories(folder);
  return folder;
}

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_plain(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

bool holds_only(const fs::path& folder, std::size_t count) {
  return static_cast<std::size_t>(
             std::distance(fs::directory_iterator(folder), fs::directory_iterator())) == count;
}

}  // namespace

TEST_CASE("fem::write_file_atomically past a file size limit keeps the previous file") {
  const fs::path folder = scratch("fem");
  const fs::path path = folder / "results.h5";
  write_plain(path, "previous");
  const std::string big(64 * 1024, 'x');
  {
    FileSizeLimit limit(8192);
    try {
      femdem::fem::write_file_atomically(path, big);
      FAIL("no error");
    } catch (const femdem::fem::Error& e) {
      const std::string what = e.what();
      CHECK(what.find(path.string() + ": cannot write: File too large") != std::string::npos);
    }
  }
  CHECK(read(path) == "previous");
  CHECK(holds_only(folder, 1));                   // no temporary
  femdem::fem::write_file_atomically(path, big);  // with room: written whole
  CHECK(read(path) == big);
}

TEST_CASE("dem::write_file_atomically past a file size limit keeps the previous file") {
  const fs::path folder = scratch("dem");
  const fs::path path = folder / "rev.h5";
  write_plain(path, "previous");
  {
    FileSizeLimit limit(4096);
    try {
      femdem::dem::write_file_atomically(path.string(), std::string(20000, 'y'));
      FAIL("no error");
    } catch (const femdem::dem::DemError& e) {
      CHECK(std::string(e.what()) == path.string() + ": cannot write: File too large");
    }
  }
  CHECK(read(path) == "previous");
  CHECK(holds_only(folder, 1));
}

TEST_CASE("a write into a folder that does not exist names the file and the cause") {
  const fs::path path = scratch("missing") / "no-such-folder" / "x.csv";
  CHECK_THROWS_WITH(femdem::fem::write_file_atomically(path, "a"),
                    path.string() + ": cannot write: No such file or directory");
}

TEST_CASE("AppendFile: a row that does not fit is cut off again, the rows before it stay") {
  const fs::path folder = scratch("append");
  const fs::path path = folder / "history.csv";
  const std::string header = "increment,q\n", row = "1,0.5\n";
  femdem::fem::write_text_atomically(path, header);
  femdem::fem::AppendFile csv;
  csv.open(path);
  csv.append(row);
  {
    FileSizeLimit limit(header.size() + row.size() + 10);
    CHECK_THROWS_WITH(csv.append("2," + std::string(100, '9') + "\n"),
                      path.string() + ": cannot write: File too large");
  }
  CHECK(read(path) == header + row);  // no half row
  csv.append("3,0.7\n");              // appending goes on once there is room
  csv.close();
  CHECK(read(path) == header + row + "3,0.7\n");
}

TEST_CASE("H5MemoryFile: nothing on disk before commit, a failed commit leaves nothing") {
  const fs::path folder = scratch("h5");
  const fs::path path = folder / "mesh.h5";
  write_plain(path, "previous");
  {
    femdem::fem::H5MemoryFile file;
    CHECK(file.id() >= 0);
    CHECK(holds_only(folder, 1));
    FileSizeLimit limit(100);  // smaller than any HDF5 file
    CHECK_THROWS_WITH(file.commit(path), path.string() + ": cannot write: File too large");
  }
  CHECK(read(path) == "previous");
  CHECK(holds_only(folder, 1));
  femdem::fem::H5MemoryFile file;
  file.commit(path);
  CHECK(read(path).rfind("\x89HDF\r\n\x1a\n", 0) == 0);  // an HDF5 file's signature
}
