#pragma once
// Shared by the libcouple tests: the small REV they all drive (60 grains, prepared once).
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_state.hpp"

namespace femdem::couple::test {

inline const dem::RevState& small_rev() {
  static const dem::RevState state = [] {
    dem::RevConfig config;
    config.n_grains = 60;
    config.seed = 42;
    return dem::prepare_rev(config);
  }();
  return state;
}

}  // namespace femdem::couple::test
