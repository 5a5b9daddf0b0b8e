#pragma once
// Minimal command-line parsing shared by femdem's tools: `--key value` and `--flag`, every
// option declared with its help line, unknown options refused. Exit codes (docs/tools.md):
// 0 success, 1 runtime failure (bad input file, refused scene), 2 usage error.
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "progress.hpp"

namespace femdem::cli {

class Arguments {
 public:
  Arguments(std::string program, std::string summary)
      : program_(std::move(program)), summary_(std::move(summary)) {}

  void option(const std::string& name, const std::string& value_name, const std::string& help,
              const std::string& default_value = "") {
    options_.push_back({name, value_name, help, default_value});
    if (!default_value.empty()) values_[name] = default_value;
  }
  /// Replaces the help's last line (the exit codes), for tools with more of them.
  void exit_codes(std::string line) { exit_codes_ = std::move(line); }
  void flag(const std::string& name, const std::string& help) {
    options_.push_back({name, "", help, ""});
  }

  // Parses argv; prints help and exits 0 on --help, prints a usage error and exits 2 on misuse.
  void parse(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
      std::string arg = argv[i];
      if (arg == "--help" || arg == "-h") {
        print_help(std::cout);
        std::exit(0);
      }
      const Option* opt = find(arg);
      if (!opt) usage_error("unknown option '" + arg + "'");
      if (opt->value_name.empty()) {
        flags_[opt->name] = true;
        continue;
      }
      if (i + 1 >= argc)
        usage_error("option '" + arg + "' needs a value <" + opt->value_name + ">");
      values_[opt->name] = argv[++i];
    }
  }

  /// Declares --quiet and --log-level, the same in every tool (see progress.hpp).
  void logging_options() {
    flag("--quiet", "print errors only (same as --log-level error)");
    option(
        "--log-level", "error|warn|info|debug",
        "how much progress to print on stderr (debug: every Newton iteration or DEM output step)",
        "info");
  }
  /// The level asked for by --quiet / --log-level (a usage error on an unknown level).
  LogLevel log_level() const {
    LogLevel level = LogLevel::info;
    if (!parse_log_level(get("--log-level").empty() ? "info" : get("--log-level"), level))
      usage_error("--log-level expects one of error, warn, info, debug, got '" +
                  get("--log-level") + "'");
    if (has_flag("--quiet")) level = LogLevel::error;
    return level;
  }
  bool has_flag(const std::string& name) const { return flags_.count(name) > 0; }

  bool has(const std::string& name) const { return values_.count(name) || flags_.count(name); }
  std::string get(const std::string& name) const {
    auto it = values_.find(name);
    return it == values_.end() ? std::string() : it->second;
  }
  std::string required(const std::string& name) const {
    if (!values_.count(name)) usage_error("missing required option '" + name + "'");
    return values_.at(name);
  }
  double number(const std::string& name) const {
    const std::string text = required(name);
    char* end = nullptr;
    const double value = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0')
      usage_error("option '" + name + "' expects a number, got '" + text + "'");
    return value;
  }
  /// An integer in [lo, hi], written in decimal digits (an optional '-' where lo < 0): the
  /// same values the YAML readers take ("1e3", "2.0", "0x10" and out-of-range values refused).
  long long integer(const std::string& name, long long lo = LLONG_MIN,
                    long long hi = LLONG_MAX) const {
    const std::string text = required(name);
    const bool negative = !text.empty() && text[0] == '-';
    unsigned long long magnitude = 0;
    if (!parse_digits(text.substr(negative ? 1 : 0), magnitude) ||
        magnitude > (negative ? 9223372036854775808ULL : 9223372036854775807ULL))
      range_error(name, text, std::to_string(lo), std::to_string(hi));
    const long long value =
        negative
            ? (magnitude == 9223372036854775808ULL ? LLONG_MIN : -static_cast<long long>(magnitude))
            : static_cast<long long>(magnitude);
    if (value < lo || value > hi) range_error(name, text, std::to_string(lo), std::to_string(hi));
    return value;
  }
  /// A non-negative integer up to 2^64 - 1 (seeds), decimal digits only.
  std::uint64_t unsigned_integer(const std::string& name) const {
    const std::string text = required(name);
    unsigned long long value = 0;
    if (!parse_digits(text, value)) range_error(name, text, "0", "18446744073709551615");
    return static_cast<std::uint64_t>(value);
  }

  [[noreturn]] void usage_error(const std::string& message) const {
    std::cerr << program_ << ": " << message << "\n(run '" << program_ << " --help' for usage)\n";
    std::exit(2);
  }

  void print_help(std::ostream& out) const {
    out << "usage: " << program_ << " [options]\n" << summary_ << "\n\noptions:\n";
    for (const auto& o : options_) {
      std::string left = "  " + o.name + (o.value_name.empty() ? "" : " <" + o.value_name + ">");
      out << left << std::string(left.size() < 30 ? 30 - left.size() : 1, ' ') << o.help;
      if (!o.default_value.empty()) out << " [default: " << o.default_value << "]";
      out << "\n";
    }
    out << "  --help                      print this help and exit\n"
        << "\n"
        << exit_codes_ << "\n";
  }

 private:
  // Decimal digits only, no sign, no overflow of 64 bits.
  static bool parse_digits(const std::string& text, unsigned long long& value) {
    if (text.empty() || text.size() > 20) return false;
    value = 0;
    for (char c : text) {
      if (c < '0' || c > '9') return false;
      const unsigned long long digit = static_cast<unsigned long long>(c - '0');
      if (value > (18446744073709551615ULL - digit) / 10) return false;
      value = value * 10 + digit;
    }
    return true;
  }
  [[noreturn]] void range_error(const std::string& name, const std::string& text,
                                const std::string& lo, const std::string& hi) const {
    usage_error("option '" + name + "' expects an integer in " + lo + ".." + hi + ", got '" + text +
                "'");
  }
  struct Option {
    std::string name, value_name, help, default_value;
  };
  const Option* find(const std::string& name) const {
    for (const auto& o : options_)
      if (o.name == name) return &o;
    return nullptr;
  }
  std::string program_, summary_;
  std::string exit_codes_ =
      "exit codes: 0 success, 1 runtime failure (message on stderr), 2 usage error";
  std::vector<Option> options_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> flags_;
};

}  // namespace femdem::cli
