#pragma once
// Shared helpers of the fuzz targets (docs/robustness.md): a private scratch folder per process,
// writing the input to a file, and the rule every target checks — a reader either returns a
// valid object or throws a std::exception with a message; anything else (a crash, a sanitizer
// report, another exception type, a hang) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace femdem::fuzz {

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("femdem-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const std::filesystem::path path = scratch() / name;
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// A refusal must say something.
inline void require_message(const std::exception& e) {
  if (std::string(e.what()).empty()) std::abort();
}

}  // namespace femdem::fuzz
