// The paper's REV under biaxial compression (SPEC.md §3, issue 2): softening, dilatancy,
// cement degradation, lateral stress control; the cohesion effect over seeds; quasi-statics.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

#include "femdem/dem/load_path.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"

using namespace femdem::dem;

namespace {

struct Curve {
  std::vector<double> eps11, q, epsv, sig22, cemented;
  double peak() const { return *std::max_element(q.begin(), q.end()); }
  // Mean q over the last 2 % of strain.
  double residual() const {
    double sum = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < q.size(); ++k)
      if (eps11[k] >= eps11.back() - 0.02) sum += q[k], ++count;
    return sum / count;
  }
};

Curve biaxial(const RevState& state, double inertial_number, double final_strain = 0.1) {
  Rev rev(state);
  PathOptions options;
  options.rate = inertial_number;
  options.final_strain = final_strain;
  options.output_every = 1e-4;
  Curve c;
  run_path(rev, PathKind::kBiaxial, options, [&](const Rev& r) {
    const RevMeasures m = measure(r, 1);
    c.eps11.push_back(1.0 - m.deformation_gradient(0, 0));
    c.epsv.push_back(1.0 - m.deformation_gradient.determinant());
    c.q.push_back(m.stress(1, 1) - m.stress(0, 0));
    c.sig22.push_back(-m.stress(1, 1));
    c.cemented.push_back(m.cemented_fraction);
  });
  return c;
}

const RevState& paper_rev(std::uint64_t seed, double p_star) {
  static std::map<std::pair<std::uint64_t, double>, RevState> cache;
  auto key = std::make_pair(seed, p_star);
  if (!cache.count(key)) {
    RevConfig config;  // the paper's parameters
    config.seed = seed;
    config.p_star = p_star;
    cache[key] = prepare_rev(config);
  }
  return cache[key];
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / v.size();
}
double deviation(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

}  // namespace

TEST_CASE("paper REV: peak then softening, dilatancy, cement loss, lateral stress held",
          "[physics][biaxial]") {
  const Curve c = biaxial(paper_rev(1, 1.0), 1e-3);
  std::printf(
      "paper REV seed 1: peak q/s2 = %.3f, residual = %.3f, final eps_v = %.4f, "
      "final cemented fraction = %.3f\n",
      c.peak(), c.residual(), c.epsv.back(), c.cemented.back());
  CHECK(c.peak() > 1.3 * c.residual());
  CHECK(c.epsv.back() < -0.01);  // dilative (eps_v positive in contraction)
  CHECK(c.cemented.front() == 1.0);
  CHECK(c.cemented.back() < 0.5);
  for (std::size_t k = 1; k < c.cemented.size(); ++k) REQUIRE(c.cemented[k] <= c.cemented[k - 1]);
  // Lateral stress within 1 % of sigma2, averaged over each 0.5 % of axial strain.
  for (double start = 0.0; start < 0.1 - 1e-9; start += 0.005) {
    std::vector<double> window;
    for (std::size_t k = 0; k < c.eps11.size(); ++k)
      if (c.eps11[k] >= start && c.eps11[k] < start + 0.005) window.push_back(c.sig22[k]);
    REQUIRE(!window.empty());
    INFO("window starting at eps11 = " << start);
    CHECK(std::abs(mean(window) - 1.0) < 0.01);
  }
}

TEST_CASE("cohesion raises the peak by a clear margin over seeds, and quasi-statics holds",
          "[physics][seeds]") {
  std::vector<double> cemented_peaks, cohesionless_peaks, slow_peaks;
  for (std::uint64_t seed : {1, 2, 3, 4, 5}) {
    cemented_peaks.push_back(biaxial(paper_rev(seed, 1.0), 1e-3, 0.04).peak());
    cohesionless_peaks.push_back(biaxial(paper_rev(seed, 0.0), 1e-3, 0.04).peak());
    slow_peaks.push_back(biaxial(paper_rev(seed, 1.0), 5e-4, 0.04).peak());
    std::printf("seed %llu: peak q/s2 p*=1: %.3f, p*=0: %.3f, p*=1 at I/2: %.3f\n",
                (unsigned long long)seed, cemented_peaks.back(), cohesionless_peaks.back(),
                slow_peaks.back());
  }
  // The p* = 0 REVs are the same packings (same seed, identical frictionless compaction), so
  // the comparison is paired: the mean gain over 5 seeds must stand clear of its standard error
  // (one-sided t test, 4 degrees of freedom: t > 2.5 is ~97 % confidence). A single seed may
  // not gain: the peak of a 400-grain REV scatters by ~0.1 sigma2 from seed to seed.
  std::vector<double> gain;
  for (std::size_t k = 0; k < cemented_peaks.size(); ++k)
    gain.push_back(cemented_peaks[k] - cohesionless_peaks[k]);
  const double t_statistic = mean(gain) / (deviation(gain) / std::sqrt(double(gain.size())));
  std::printf(
      "cohesion margin %.3f (paired t = %.2f), seed scatter of the peak %.3f; halving I "
      "moves the mean peak by %.3f\n",
      mean(gain), t_statistic, deviation(cemented_peaks),
      std::abs(mean(slow_peaks) - mean(cemented_peaks)));
  CHECK(mean(gain) > 0.0);
  CHECK(t_statistic > 2.5);
  CHECK(std::abs(mean(slow_peaks) - mean(cemented_peaks)) < deviation(cemented_peaks));
}
