#include "femdem/couple/point_exchange.hpp"

#include <numeric>

namespace femdem::couple {

void pack_point_result(const PointResult& r, std::span<double> out) {
  std::size_t o = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) out[o++] = r.P(i, j);
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) out[o++] = r.sigma(i, j);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out[o++] = r.A(i, j);
  out[o++] = r.cemented_fraction;
  out[o++] = r.coordination;
  out[o++] = r.work_density;
  // Step counts stay exact as doubles up to 2^53.
  out[o++] = static_cast<double>(r.relax_steps);
  out[o++] = static_cast<double>(r.dem_steps);
  out[o++] = r.failure.empty() ? 0.0 : 1.0;
}

namespace {
// Step counts from a record that came through a file: a count, or 0 when it is not one.
std::uint64_t as_count(double v) {
  return v >= 0.0 && v < 9.0e18 ? static_cast<std::uint64_t>(v) : 0;
}
}  // namespace

PointResult unpack_point_result(std::span<const double> in) {
  PointResult r;
  std::size_t o = 0;
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r.P(i, j) = in[o++];
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) r.sigma(i, j) = in[o++];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) r.A(i, j) = in[o++];
  r.cemented_fraction = in[o++];
  r.coordination = in[o++];
  r.work_density = in[o++];
  r.relax_steps = as_count(in[o++]);
  r.dem_steps = as_count(in[o++]);
  if (in[o++] != 0.0) r.failure = "the REV did not respond (evaluated by another process)";
  return r;
}

std::vector<std::size_t> LocalExchange::owned(std::size_t n) const {
  std::vector<std::size_t> all(n);
  std::iota(all.begin(), all.end(), std::size_t{0});
  return all;
}

}  // namespace femdem::couple
