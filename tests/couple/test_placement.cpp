// Where Gauss points are evaluated (docs/cosim.md): the cost-balanced split and the numeric
// record that carries a point's result between processes.
#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

#include "couple_test_support.hpp"
#include "femdem/couple/file_exchange.hpp"

using namespace femdem;

TEST_CASE("balanced_ranges: contiguous, covering, cost-balanced, deterministic", "[couple]") {
  SECTION("equal costs: an even split") {
    const auto r = couple::balanced_ranges(10, 3, {});
    REQUIRE(r.size() == 4);
    CHECK(r.front() == 0);
    CHECK(r.back() == 10);
    for (int i = 0; i < 3; ++i) CHECK((r[i + 1] - r[i] == 3 || r[i + 1] - r[i] == 4));
  }
  SECTION("one expensive point gets a part of its own") {
    std::vector<double> cost(8, 1.0);
    cost[5] = 100.0;  // a REV in the shear band, many relaxation steps
    const auto r = couple::balanced_ranges(8, 2, cost);
    // Part 0 takes the cheap points before the expensive one, part 1 the rest.
    CHECK(r == std::vector<std::size_t>{0, 5, 8});
  }
  SECTION("the largest part cost is within one point of the ideal") {
    std::vector<double> cost(64);
    for (std::size_t q = 0; q < cost.size(); ++q) cost[q] = 1.0 + double((q * 37) % 11);
    const double total = std::accumulate(cost.begin(), cost.end(), 0.0);
    for (int parts : {2, 3, 5, 8}) {
      const auto r = couple::balanced_ranges(cost.size(), parts, cost);
      REQUIRE(r == couple::balanced_ranges(cost.size(), parts, cost));  // deterministic
      for (int i = 0; i < parts; ++i) {
        REQUIRE(r[i] <= r[i + 1]);
        const double part = std::accumulate(cost.begin() + r[i], cost.begin() + r[i + 1], 0.0);
        CHECK(part <= total / parts + 11.0);
      }
    }
  }
  SECTION("more parts than points: empty parts, still covering") {
    const auto r = couple::balanced_ranges(2, 4, {});
    CHECK(r.front() == 0);
    CHECK(r.back() == 2);
    for (int i = 0; i < 4; ++i) CHECK(r[i] <= r[i + 1]);
  }
}

TEST_CASE("a point result survives its numeric record bit for bit", "[couple]") {
  couple::PointResult r;
  r.P << 1.25, -2.5e-7, 3.0 / 7.0, -101.0;
  r.sigma << 0.1, 0.2, 0.2, -0.3;
  for (int i = 0; i < 16; ++i) r.A(i / 4, i % 4) = 1.0 / (i + 3);
  r.cemented_fraction = 0.625;
  r.coordination = 4.0625;
  r.work_density = 1234.5678;
  r.relax_steps = 123456789;
  r.dem_steps = (1ull << 52) + 3;
  std::vector<double> record(couple::kPointRecordSize);
  couple::pack_point_result(r, record);
  const couple::PointResult back = couple::unpack_point_result(record);
  CHECK(back.P == r.P);
  CHECK(back.sigma == r.sigma);
  CHECK(back.A == r.A);
  CHECK(back.cemented_fraction == r.cemented_fraction);
  CHECK(back.coordination == r.coordination);
  CHECK(back.work_density == r.work_density);
  CHECK(back.relax_steps == r.relax_steps);
  CHECK(back.dem_steps == r.dem_steps);
  CHECK(back.failure.empty());
  r.failure = "relaxation blew up";
  couple::pack_point_result(r, record);
  CHECK_FALSE(couple::unpack_point_result(record).failure.empty());
}

// The file exchange splits a request by the DEM steps each point will take, computed from its
// trial F before any REV runs: with a fixed-length relaxation (tolerances 0) that plan is the
// evaluation's exact step count, in any frame; the condensed tangent adds its per-grain share.
TEST_CASE("planned_point_cost = the DEM steps an evaluation takes", "[couple]") {
  const dem::RevState& rev = couple::test::small_rev();
  couple::RevLawOptions law;
  law.sigma2 = 100.0;
  law.inertial_number = 1e-2;
  law.unbalanced_tolerance = 0.0;  // the relaxation runs to its cap
  law.kinetic_tolerance = 0.0;
  law.max_relax_steps = 150;
  law.relax_per_deform_step = 0.3;
  law.tangent = couple::TangentKind::elastic;
  const double grains = static_cast<double>(rev.size());
  const fem::Mat2 F_n = fem::Mat2::Identity();
  for (const double strain : {1e-6, 2e-4, 1e-3, 4e-3}) {  // relaxation capped by both rules
    const fem::Mat2 F =
        (fem::Mat2() << 1.0 - strain, 0.3 * strain, 0.0, 1.0 + 0.5 * strain).finished();
    const couple::PointResult r = couple::evaluate_rev_point(rev, F, false, law, nullptr);
    REQUIRE(r.failure.empty());
    const double planned = couple::planned_point_cost(F_n, F, rev.time_step, grains, false, law);
    INFO("strain " << strain << ": planned " << planned << ", ran " << r.dem_steps);
    CHECK(planned == static_cast<double>(r.dem_steps));
    // The same evaluation in a rotated frame plans the same steps.
    couple::RevLawOptions rotated = law;
    const double a = 0.7;
    rotated.frame << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
    const fem::Mat2 F_rotated = rotated.frame.transpose() * F * rotated.frame;
    CHECK(couple::planned_point_cost(F_n, F_rotated, rev.time_step, grains, false, rotated) ==
          planned);
    // Tangents: elastic costs nothing extra, perturbation five evaluations, condensed its LU.
    CHECK(couple::planned_point_cost(F_n, F, rev.time_step, grains, true, law) == planned);
    couple::RevLawOptions probes = law, condensed = law;
    probes.tangent = couple::TangentKind::perturbation;
    condensed.tangent = couple::TangentKind::condensed;
    CHECK(couple::planned_point_cost(F_n, F, rev.time_step, grains, true, probes) == 5.0 * planned);
    CHECK(couple::planned_point_cost(F_n, F, rev.time_step, grains, true, condensed) ==
          planned + couple::kCondensedStepsPerGrain * grains);
  }
}
