// The progress display shared by the tools (tools/common/progress.hpp): what a log file gets,
// what a terminal gets, the level filter and the time-left estimate.
#include <catch2/catch.hpp>
#include <sstream>
#include <thread>

#include "progress.hpp"

using femdem::cli::LogLevel;
using femdem::cli::Progress;

TEST_CASE("plain log lines when not on a terminal", "[progress]") {
  std::ostringstream out;
  {
    Progress p("tool", LogLevel::info, out, /*interactive=*/0);
    p.set_total(4, "increment");
    p.set_points(32);
    p.info("mesh: 8 elements");
    p.iteration(0, 1.0, 10.0);  // debug only: not in an info log
    p.step_done(1, "increment 1");
    p.step_done(4, "increment 4");
  }
  const std::string text = out.str();
  CHECK(text.find("\r") == std::string::npos);
  CHECK(text.find("\033") == std::string::npos);
  CHECK(text.find("tool: mesh: 8 elements\n") != std::string::npos);
  CHECK(text.find("newton") == std::string::npos);
  // An increment before the end gets elapsed time and time left; the last one no estimate.
  CHECK(text.find("tool: increment 1  (elapsed 0s, left ~0s)\n") != std::string::npos);
  CHECK(text.find("tool: increment 4  (elapsed 0s)\n") != std::string::npos);
}

TEST_CASE("log levels filter messages", "[progress]") {
  std::ostringstream quiet, debug;
  {
    Progress q("t", LogLevel::error, quiet, 0);
    q.info("info line");
    q.warn("warn line");
    q.step_done(1, "increment 1");
    q.message(LogLevel::error, "error line");
  }
  CHECK(quiet.str() == "t: error line\n");
  {
    Progress d("t", LogLevel::debug, debug, 0);
    d.iteration(2, 1e-3, 1.0);
  }
  CHECK(debug.str().find("t:   newton 2  |R| 0.001  |R|/ref 0.001") != std::string::npos);
}

TEST_CASE("one rewritten status line on a terminal", "[progress]") {
  std::ostringstream out;
  {
    Progress p("run", LogLevel::info, out, /*interactive=*/1);
    p.set_total(10, "eps11");
    p.set_points(4);
    p.set_done(0);
    p.step_done(0.5, "increment 7", 7);
    p.iteration(3, 2e-3, 1.0);
    const std::string status = p.status();
    CHECK(status.find("increment 7  eps11 0.5/10") != std::string::npos);
    CHECK(status.find("newton 3") != std::string::npos);
    CHECK(status.find("|R|/ref 2.00e-03") != std::string::npos);
    CHECK(status.find("gauss points evaluated 4") != std::string::npos);
    // Within an iteration: the points done so far; gone once all are done.
    p.points_in_iteration(100, 512);
    CHECK(p.status().find("gauss points 100/512") != std::string::npos);
    p.points_in_iteration(512, 512);
    CHECK(p.status().find("gauss points 512/512") == std::string::npos);
  }
  const std::string text = out.str();
  CHECK(text.rfind("\r\033[Krun: eps11 0/10", 0) == 0);  // starts with a redraw
  CHECK(text.find("run: increment 7  (elapsed 0s, left ~") != std::string::npos);
  CHECK(text.back() == '\n');  // finish() ends the line
}

TEST_CASE("time left: elapsed time scaled by the work left", "[progress]") {
  std::ostringstream out;
  Progress p("t", LogLevel::info, out, 0);
  p.set_total(4, "increment");
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  p.set_done(1);  // 1 of 4 after ~1.1 s: ~3.3 s left
  const std::string status = p.status();
  CHECK(status.find("elapsed 1s") != std::string::npos);
  CHECK(status.find("left ~3s") != std::string::npos);
}

TEST_CASE("durations and levels parse", "[progress]") {
  CHECK(femdem::cli::format_duration(42.4) == "42s");
  CHECK(femdem::cli::format_duration(187) == "3m07s");
  CHECK(femdem::cli::format_duration(7500) == "2h05m");
  LogLevel level = LogLevel::info;
  CHECK(femdem::cli::parse_log_level("debug", level));
  CHECK(level == LogLevel::debug);
  CHECK_FALSE(femdem::cli::parse_log_level("loud", level));
}

TEST_CASE("a line stream hands over complete lines", "[progress]") {
  std::vector<std::string> lines;
  {
    femdem::cli::LineStream s([&](const std::string& line) { lines.push_back(line); });
    s << "increment " << 3 << "  eps11 0.01\n"
      << "partial";
  }
  REQUIRE(lines.size() == 2);
  CHECK(lines[0] == "increment 3  eps11 0.01");
  CHECK(lines[1] == "partial");
}
