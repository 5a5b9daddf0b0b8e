#pragma once
// Progress of a long run, shared by the tools (fem-run, femdem run, dem-run).
//
// On a terminal (stderr is a tty) one status line is rewritten in place:
//   femdem run: increment 7/20  newton 3  |R|/ref 2.1e-03  gauss points 96  2m05s  left ~4m12s
// and messages (increment summaries, warnings) are printed above it. Otherwise (a log file, a
// pipe, a batch job) every status update that matters becomes one plain line, so that a log
// stays readable: increments at level info, Newton iterations at level debug.
//
// Levels: error < warn < info < debug; --quiet is --log-level error. Everything goes to stderr,
// so that what a tool prints on stdout (key=value summaries) stays machine-readable.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>
#include <streambuf>
#include <string>

namespace femdem::cli {

enum class LogLevel { error = 0, warn = 1, info = 2, debug = 3 };

inline bool parse_log_level(const std::string& text, LogLevel& level) {
  if (text == "error")
    level = LogLevel::error;
  else if (text == "warn")
    level = LogLevel::warn;
  else if (text == "info")
    level = LogLevel::info;
  else if (text == "debug")
    level = LogLevel::debug;
  else
    return false;
  return true;
}

/// "45s", "3m07s", "2h05m".
inline std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char text[32];
  const long s = std::lround(seconds);
  if (s < 60)
    std::snprintf(text, sizeof text, "%lds", s);
  else if (s < 3600)
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  else
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s % 3600) / 60);
  return text;
}

class Progress {
 public:
  using Clock = std::chrono::steady_clock;

  /// `name` prefixes every line. `interactive` defaults to "stderr is a terminal".
  Progress(std::string name, LogLevel level, std::ostream& out = std::cerr, int interactive = -1)
      : name_(std::move(name)),
        level_(level),
        out_(out),
        interactive_(interactive < 0 ? ::isatty(STDERR_FILENO) == 1 : interactive == 1),
        start_(Clock::now()) {}
  ~Progress() { finish(); }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  LogLevel level() const { return level_; }
  bool enabled(LogLevel level) const { return level <= level_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

  /// The amount of work the estimate of the time left is based on (e.g. nominal increments).
  void set_total(double total, std::string unit) {
    total_ = total;
    unit_ = std::move(unit);
  }
  /// Work done so far, in the unit of set_total.
  void set_done(double done) {
    done_ = done;
    iteration_ = -1;
    draw();
  }
  /// Work done after an increment, with its one-line summary: a permanent line at level info
  /// (with elapsed time and time left), the status line redrawn below it on a terminal.
  void step_done(double done, const std::string& summary, int increment = -1) {
    done_ = done;
    if (increment >= 0) increment_ = increment;
    iteration_ = -1;
    std::string timing = "elapsed " + format_duration(elapsed());
    if (total_ > 0 && done_ > 0 && done_ < total_)
      timing += ", left ~" + format_duration(elapsed() * (total_ - done_) / done_);
    message(LogLevel::info, summary + "  (" + timing + ")");
  }
  /// The number of Gauss points, so that iterations can be reported as points evaluated.
  void set_points(long long points) { points_ = points; }

  /// Gauss points evaluated so far in the current Newton iteration (a REV-heavy iteration can
  /// take minutes): shown on the status line of a terminal.
  void points_in_iteration(long long done, long long total) {
    iteration_points_done_ = done;
    iteration_points_total_ = total;
    draw();
  }

  /// One Newton iteration of the increment after `done`: its index and relative residual.
  void iteration(int index, double residual, double reference) {
    iteration_ = index;
    relative_residual_ = reference > 0 ? residual / reference : residual;
    points_done_ += points_;
    if (!interactive_ && enabled(LogLevel::debug)) {
      std::ostringstream line;
      line << "  newton " << index << "  |R| " << residual << "  |R|/ref " << relative_residual_;
      message(LogLevel::debug, line.str());
      return;
    }
    draw();
  }

  /// A permanent line (above the status line on a terminal).
  void message(LogLevel level, const std::string& text) {
    if (!enabled(level)) return;
    clear_line();
    out_ << name_ << ": " << text << "\n";
    out_.flush();
    drawn_ = false;
    draw();
  }
  void info(const std::string& text) { message(LogLevel::info, text); }
  void warn(const std::string& text) { message(LogLevel::warn, "warning: " + text); }
  void debug(const std::string& text) { message(LogLevel::debug, text); }

  /// The status line as text (also what a non-terminal increment line says).
  std::string status() const {
    std::ostringstream s;
    char number[64];
    if (increment_ >= 0) s << "increment " << increment_ << "  ";
    if (total_ > 0) {
      std::snprintf(number, sizeof number, "%g/%g", done_, total_);
      s << unit_ << " " << number;
    } else if (!unit_.empty()) {
      s << unit_ << " " << done_;
    }
    if (iteration_ >= 0) {
      std::snprintf(number, sizeof number, "%.2e", relative_residual_);
      s << "  newton " << iteration_ << "  |R|/ref " << number;
    }
    if (iteration_points_total_ > 0 && iteration_points_done_ < iteration_points_total_)
      s << "  gauss points " << iteration_points_done_ << "/" << iteration_points_total_;
    if (points_ > 0) s << "  gauss points evaluated " << points_done_;
    const double t = elapsed();
    s << "  elapsed " << format_duration(t);
    if (total_ > 0 && done_ > 0 && done_ < total_)
      s << "  left ~" << format_duration(t * (total_ - done_) / done_);
    return s.str();
  }

  /// Ends the status line (a terminal gets its final state kept).
  void finish() {
    if (interactive_ && drawn_) {
      out_ << "\n";
      out_.flush();
    }
    drawn_ = false;
  }

 private:
  void clear_line() {
    if (interactive_ && drawn_) out_ << "\r\033[K";
  }
  void draw() {
    if (!interactive_ || !enabled(LogLevel::info)) return;
    // At most ~10 redraws a second: a REV-heavy run reports many iterations per second.
    const auto now = Clock::now();
    if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
    last_draw_ = now;
    out_ << "\r\033[K" << name_ << ": " << status();
    out_.flush();
    drawn_ = true;
  }

  std::string name_;
  LogLevel level_;
  std::ostream& out_;
  bool interactive_;
  Clock::time_point start_, last_draw_{};
  double total_ = 0.0, done_ = 0.0;
  std::string unit_;
  int iteration_ = -1, increment_ = -1;
  double relative_residual_ = 0.0;
  long long points_ = 0, points_done_ = 0;
  long long iteration_points_done_ = 0, iteration_points_total_ = 0;
  bool drawn_ = false;
};

/// An ostream whose complete lines go to a callback: lets a library that logs to a stream
/// (couple::run_biaxial) feed the progress display without knowing about it.
class LineStream : public std::ostream {
 public:
  template <class Callback>
  explicit LineStream(Callback callback) : std::ostream(nullptr), buffer_(std::move(callback)) {
    rdbuf(&buffer_);
  }
  ~LineStream() override { buffer_.flush_partial(); }

 private:
  class Buffer : public std::streambuf {
   public:
    template <class Callback>
    explicit Buffer(Callback callback) : callback_(std::move(callback)) {}
    void flush_partial() {
      if (!line_.empty()) callback_(line_);
      line_.clear();
    }

   protected:
    int_type overflow(int_type c) override {
      if (c == traits_type::eof()) return traits_type::not_eof(c);
      if (c == '\n') {
        callback_(line_);
        line_.clear();
      } else {
        line_.push_back(static_cast<char>(c));
      }
      return c;
    }

   private:
    std::function<void(const std::string&)> callback_;
    std::string line_;
  };
  Buffer buffer_;
};

}  // namespace femdem::cli
