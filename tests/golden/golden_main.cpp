// golden-check NAME...: recompute the named golden tables and compare them with the committed
//   files (tests/golden/data/NAME.golden); exit 1 on any difference, listing each.
// golden-regenerate [NAME...]: rewrite the files from the code (all tables if none named), with
//   their provenance; refused where the environment variable CI is set (a CI run must check
//   the committed files, never replace them).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "golden_tables.hpp"

namespace {

using femdem::golden::Table;

const std::map<std::string, std::function<Table()>>& tables() {
  static const std::map<std::string, std::function<Table()>> t = {
      {"contact_law", femdem::golden::contact_law_table},
      {"rev_homogenized", femdem::golden::rev_homogenized_table}};
  return t;
}

std::string path_of(const std::string& name) {
  return std::string(FEMDEM_GOLDEN_DIR) + "/data/" + name + ".golden";
}

// The source tree's commit, "-dirty" if tracked files differ from it ("unknown" without git).
std::string source_commit() {
  const std::string git = "git -C '" + std::string(FEMDEM_SOURCE_DIR) + "' ";
  auto run = [](const std::string& command) {
    std::string out;
    if (FILE* p = popen((command + " 2>/dev/null").c_str(), "r")) {
      char buffer[256];
      while (std::fgets(buffer, sizeof buffer, p)) out += buffer;
      if (pclose(p) != 0) return std::string();
    }
    while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
    return out;
  };
  std::string commit = run(git + "rev-parse HEAD");
  if (commit.empty()) return "unknown (no git)";
  if (!run(git + "status --porcelain --untracked-files=no").empty()) commit += "-dirty";
  return commit;
}

int usage(const char* program, bool regenerate) {
  std::fprintf(stderr, "usage: %s %s\ntables:", program, regenerate ? "[NAME...]" : "NAME...");
  for (const auto& [name, _] : tables()) std::fprintf(stderr, " %s", name.c_str());
  std::fprintf(stderr, "\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef FEMDEM_GOLDEN_REGENERATE
  constexpr bool regenerate = true;
#else
  constexpr bool regenerate = false;
#endif
  std::vector<std::string> names(argv + 1, argv + argc);
  for (const auto& n : names)
    if (n == "-h" || n == "--help" || !tables().count(n)) return usage(argv[0], regenerate);
  if (names.empty()) {
    if (!regenerate) return usage(argv[0], regenerate);
    for (const auto& [name, _] : tables()) names.push_back(name);
  }
  if (regenerate && std::getenv("CI")) {
    std::fprintf(stderr,
                 "%s: refused: the environment variable CI is set. Golden files are regenerated "
                 "by hand, after a deliberate change of the physics, and the diff reviewed "
                 "(docs/golden.md); a CI run checks them (ctest -R golden).\n",
                 argv[0]);
    return 1;
  }
  int failures = 0;
  try {
    for (const auto& name : names) {
      const Table table = tables().at(name)();
      const std::string path = path_of(name);
      if (regenerate) {
        std::string command = "build/bin/golden-regenerate";
        for (int k = 1; k < argc; ++k) command += std::string(" ") + argv[k];
        femdem::golden::write_golden(table, path, source_commit(), command);
        std::printf("%s: %zu rows written\n", path.c_str(), table.rows.size());
        continue;
      }
      const auto mismatches = femdem::golden::compare_golden(table, path);
      for (const auto& m : mismatches) std::printf("MISMATCH %s\n", m.c_str());
      std::printf("%s: %zu rows, %zu mismatches\n", path.c_str(), table.rows.size(),
                  mismatches.size());
      failures += mismatches.empty() ? 0 : 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", argv[0], e.what());
    return 1;
  }
  return failures ? 1 : 0;
}
