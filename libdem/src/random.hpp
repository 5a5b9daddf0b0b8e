#pragma once
// Portable random numbers (internal): std::mt19937_64's sequence is fixed by the standard, but
// the distributions are not, so doubles are made here from the raw 53 high bits.
#include <cstdint>
#include <random>

namespace femdem::dem::detail {

class UniformRandom {
 public:
  explicit UniformRandom(std::uint64_t seed) : engine_(seed) {}
  double operator()() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace femdem::dem::detail
