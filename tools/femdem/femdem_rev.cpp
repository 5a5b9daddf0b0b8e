// femdem-rev: the REV tool of the file-based co-simulation (docs/cosim.md). Evaluates one part
// of a request file written by `femdem run --exchange` and writes its response file next to it.
// Runs anywhere the files are visible: by make -j, a shell loop or a scheduler's job array. With
// --serve it is a REV server instead: started once per part, it answers every request of the
// run and keeps the REV states in memory between them.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "allocator.hpp"
#include "cli.hpp"
#include "femdem/couple/file_exchange.hpp"

int main(int argc, char** argv) {
  femdem::cli::keep_freed_memory_in_process();  // see allocator.hpp: page faults in the tangent
  femdem::cli::Arguments args(
      "femdem-rev",
      "Evaluates the Gauss-point REVs of part I of K of a co-simulation request file\n"
      "(EXCHANGE/MATERIAL/request-N.h5) and writes EXCHANGE/MATERIAL/response-N-part-I-of-K.h5\n"
      "(atomically). The converged REV states come from the files of the request's base.\n"
      "With --serve, stays up instead and answers every request of part I/K of a\n"
      "`femdem run --servers` run, keeping the REV states in memory (docs/cosim.md).");
  args.option("--request", "file.h5", "request file written by femdem run --exchange");
  args.option("--serve", "exchange",
              "stay up and answer the requests of part I/K in every material folder of this "
              "exchange folder (femdem run --servers), keeping the REV states in memory, until "
              "EXCHANGE/stop appears");
  args.option("--idle-exit-s", "seconds",
              "with --serve: exit after this long without a request (a FEM process that was "
              "killed writes no stop file)",
              "3600");
  args.option("--part", "I/K", "which part (0-based I) of K; K must match the request", "0/1");
  args.option("--threads", "N", "threads for this part's points (0: all cores)", "1");
  args.parse(argc, argv);
  // I/K in decimal digits, range-checked like every integer option (sscanf's %d overflows).
  int part = 0, parts = 1;
  {
    const std::string text = args.get("--part");
    const auto slash = text.find('/');
    auto digits = [](const std::string& d, int& value) {
      if (d.empty() || d.size() > 6 || d.find_first_not_of("0123456789") != std::string::npos)
        return false;
      value = std::stoi(d);
      return true;
    };
    if (slash == std::string::npos || !digits(text.substr(0, slash), part) ||
        !digits(text.substr(slash + 1), parts) || parts < 1 || parts > 100000 || part >= parts)
      args.usage_error("--part expects I/K with 0 <= I < K <= 100000, got '" + text + "'");
  }
  const long long threads = args.integer("--threads", 0, 1024);
  if (args.has("--serve") == args.has("--request"))
    args.usage_error("give either --request FILE or --serve EXCHANGE");
  try {
    const auto start = std::chrono::steady_clock::now();
    if (args.has("--serve")) {
      const double idle = args.number("--idle-exit-s");
      if (!(idle > 0)) args.usage_error("--idle-exit-s must be > 0");
      const femdem::couple::ServeReport report = femdem::couple::serve_requests(
          args.get("--serve"), part, parts, static_cast<int>(threads), idle);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf(
          "server %d/%d: %lld requests, %lld gathers, %lld moves, %llu DEM steps, %llu points "
          "reused, %.2f s (read %.3f, evaluate %.3f, write %.3f)\n",
          part, parts, report.requests, report.gathers, report.moves,
          (unsigned long long)report.dem_steps, (unsigned long long)report.reused, wall,
          report.read_s, report.evaluate_s, report.write_s);
      return 0;
    }
    const femdem::couple::PartReport report = femdem::couple::evaluate_request_part(
        args.required("--request"), part, parts, static_cast<int>(threads));
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf(
        "part %d/%d: points %zu..%zu, %llu DEM steps, %d failed, %.2f s (read %.3f, evaluate "
        "%.3f, write %.3f) -> %s\n",
        part, parts, report.first, report.first + report.count - (report.count ? 1 : 0),
        (unsigned long long)report.dem_steps, report.failures, wall, report.read_s,
        report.evaluate_s, report.write_s, report.response.string().c_str());
  } catch (const std::exception& e) {
    std::cerr << "femdem-rev: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
