#pragma once
// The one exception type of libdem: every refusal (bad input, unstable scene, too small a cell)
// says what went wrong and what to change.
#include <stdexcept>
#include <string>

namespace femdem::dem {

class DemError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace femdem::dem
