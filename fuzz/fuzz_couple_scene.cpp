// Fuzz target: the `femdem run` scene reader (YAML file -> couple::BiaxialScene).
#include <cstdint>

#include "femdem/couple/biaxial.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = femdem::fuzz::write_input("scene.yaml", data, size);
  try {
    const femdem::couple::BiaxialScene scene = femdem::couple::load_biaxial_scene(path);
    if (!(scene.sigma2 > 0.0) || scene.nx < 1 || scene.ny < 1 || scene.increments < 1)
      std::abort();  // accepted scenes must be runnable
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
