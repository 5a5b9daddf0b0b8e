// Fuzz target: the REV config reader (YAML text -> dem::RevConfig).
#include <cstdint>
#include <string>

#include "femdem/dem/rev_config.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const femdem::dem::RevConfig config = femdem::dem::parse_rev_config(text, "fuzz.yaml");
    // Accepted configs are usable: the documented ranges hold.
    if (!(config.n_grains >= 1)) std::abort();
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
