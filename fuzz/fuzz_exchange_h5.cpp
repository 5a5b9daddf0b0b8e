// Fuzz target: the co-simulation request reader (femdem-rev's input), on mutations of a valid
// request file (fuzz_h5_mutation.hpp). The valid request asks for one Gauss point of a 20-grain
// REV, so an accepted mutation is evaluated for real, quickly.
#include <cstdint>

#include "femdem/couple/file_exchange.hpp"
#include "femdem/dem/preparation.hpp"
#include "fuzz_h5_mutation.hpp"
#include "fuzz_input.hpp"

namespace {
// The exchange folder with initial-0.h5 and a valid request-0.h5 (written by FileExchange
// itself: its wait for the response times out at once).
std::filesystem::path base_request() {
  static const std::filesystem::path path = [] {
    femdem::dem::RevConfig config;
    config.n_grains = 20;
    config.seed = 3;
    femdem::couple::FileExchangeOptions options;
    options.directory = femdem::fuzz::scratch() / "exchange";
    options.wait_seconds = 0.0;
    femdem::couple::RevLawOptions law;
    law.inertial_number = 1e-2;
    law.max_relax_steps = 50;
    femdem::couple::FileExchange exchange(options, "domain", {femdem::dem::prepare_rev(config)},
                                          law);
    std::vector<femdem::fem::Mat2> F{femdem::fem::Mat2::Identity()};
    F[0](1, 1) = 0.999;
    std::vector<femdem::couple::PointResult> results(1);
    try {
      exchange.share(F, true, results);
    } catch (const std::exception&) {  // no response: expected
    }
    const auto request = options.directory / "domain" / "request-0.h5";
    const auto copy = femdem::fuzz::scratch() / "base-request.h5";
    std::filesystem::copy_file(request, copy, std::filesystem::copy_options::overwrite_existing);
    return copy;
  }();
  return path;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  const auto base = base_request();
  const auto path = femdem::fuzz::scratch() / "exchange" / "domain" / "request-0.h5";
  femdem::fuzz::mutate_h5(base, path, in);
  try {
    (void)femdem::couple::evaluate_request_part(path, 0, 1, 1);
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
