// Fuzz target: the `fem-run` scene reader (YAML file -> fem::Scene). The mesh it names is
// looked up next to the scene; the corpus uses a generated rectangle (no file).
#include <cstdint>

#include "femdem/fem/scene.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = femdem::fuzz::write_input("fem-scene.yaml", data, size);
  try {
    (void)femdem::fem::load_scene(path);
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
