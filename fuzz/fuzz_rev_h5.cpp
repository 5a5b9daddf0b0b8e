// Fuzz target: the REV state file reader (dem::load_rev), on mutations of a valid file
// (fuzz_h5_mutation.hpp). An accepted state must be consistent: equal array sizes, contacts
// that name existing grains, finite positions and a regular cell.
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_io.hpp"
#include "fuzz_h5_mutation.hpp"
#include "fuzz_input.hpp"

namespace {
std::filesystem::path base_file() {
  static const std::filesystem::path path = [] {
    femdem::dem::RevConfig config;
    config.n_grains = 20;
    config.seed = 3;
    const auto p = femdem::fuzz::scratch() / "base-rev.h5";
    femdem::dem::save_rev(p.string(), femdem::dem::prepare_rev(config), "n_grains: 20\n");
    return p;
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const auto path = femdem::fuzz::scratch() / "mutated-rev.h5";
  femdem::fuzz::mutate_h5(base_file(), path, in);
  try {
    const femdem::dem::RevState s = femdem::dem::load_rev(path.string());
    const std::size_t n = s.radius.size();
    if (s.sx.size() != n || s.sy.size() != n || s.vx.size() != n || s.vy.size() != n ||
        s.omega.size() != n || s.pair_second.size() != s.pair_first.size() ||
        s.tangential_force.size() != s.pair_first.size() ||
        s.pair_flags.size() != s.pair_first.size())
      std::abort();
    for (std::size_t k = 0; k < s.pair_first.size(); ++k)
      if (s.pair_first[k] >= n || s.pair_second[k] >= n) std::abort();
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(s.sx[i]) || !std::isfinite(s.sy[i]) || !(s.radius[i] > 0.0)) std::abort();
    if (!s.h.allFinite() || !(std::abs(s.h.determinant()) > 0.0)) std::abort();
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
