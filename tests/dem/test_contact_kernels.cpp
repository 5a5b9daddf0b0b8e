// The two contact loops (libdem/src/contact_loop.hpp) give the same bits: the AVX-512 one is a
// speed option, never a different result. Checked on whole runs (preparation with its servo,
// biaxial compression with sliding, bond breakage and pairs opening, simple shear across cell
// remaps), with and without the energy ledger, on REVs whose pair counts leave a partial last
// vector block.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <vector>

#include "contact_loop.hpp"
#include "femdem/dem/contact_kernel.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/load_path.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev.hpp"
#include "grain_motion.hpp"
#include "test_helpers.hpp"

using namespace femdem::dem;
using femdem::dem::testing::require_identical;

namespace {

// Sets the process-wide kernel for a scope and restores the automatic choice after it.
struct KernelScope {
  explicit KernelScope(ContactKernel kernel) { set_contact_kernel(kernel); }
  ~KernelScope() { set_contact_kernel(ContactKernel::automatic); }
};

struct Run {
  RevState prepared, biaxial, shear;
  Eigen::Matrix2d biaxial_stress, shear_stress;
};

Run run_with(ContactKernel kernel, const RevConfig& config, bool track_energy) {
  KernelScope scope(kernel);
  Run run;
  run.prepared = prepare_rev(config);
  RevState start = run.prepared;
  start.track_energy = track_energy;
  PathOptions options;
  options.final_strain = 0.03;  // past the peak of the cemented REV: slip, breakage, opening
  {
    Rev rev(start);
    run_path(rev, PathKind::kBiaxial, options, nullptr);
    run.biaxial = rev.state();
    run.biaxial_stress = rev.contact_stress();
  }
  {
    Rev rev(start);
    options.final_strain = 0.6;  // simple shear across cell remaps
    options.rate = 1e-2;
    run_path(rev, PathKind::kShear, options, nullptr);
    run.shear = rev.state();
    run.shear_stress = rev.contact_stress();
  }
  return run;
}

}  // namespace

TEST_CASE("the AVX-512 contact loop gives the scalar loop's bits", "[kernel]") {
  if (!avx512_contact_kernel_available()) {
    WARN("this CPU has no AVX-512F: only the scalar contact loop runs here, nothing to compare");
    CHECK(active_contact_kernel() == ContactKernel::scalar);
    return;
  }
  struct Case {
    int grains;
    double p_star;
    bool track_energy;
  };
  for (const Case& c : {Case{80, 1.0, true}, Case{80, 0.0, false}, Case{123, 1.0, false}}) {
    CAPTURE(c.grains, c.p_star, c.track_energy);
    RevConfig config;
    config.n_grains = c.grains;
    config.p_star = c.p_star;
    config.seed = 3;
    const Run scalar = run_with(ContactKernel::scalar, config, c.track_energy);
    const Run vector = run_with(ContactKernel::avx512, config, c.track_energy);
    // The runs did what they are meant to exercise.
    REQUIRE(scalar.biaxial.pair_first.size() % 8 != 0);
    REQUIRE(scalar.shear.remaps >= 1);
    if (c.p_star > 0)
      REQUIRE(scalar.biaxial.broken_by_sliding + scalar.biaxial.broken_by_opening > 0);
    require_identical(scalar.prepared, vector.prepared);
    require_identical(scalar.biaxial, vector.biaxial);
    require_identical(scalar.shear, vector.shear);
    REQUIRE(scalar.biaxial_stress == vector.biaxial_stress);
    REQUIRE(scalar.shear_stress == vector.shear_stress);
  }
}

TEST_CASE("one force evaluation: both loops give the same forces, torques and sums", "[kernel]") {
  if (!avx512_contact_kernel_available()) {
    WARN("this CPU has no AVX-512F: nothing to compare");
    return;
  }
  RevConfig config;
  config.n_grains = 60;
  config.seed = 9;
  RevState state = prepare_rev(config);
  // Give the grains velocities and spins so that every term of the law is non-zero.
  for (std::size_t g = 0; g < state.radius.size(); ++g) {
    state.vx[g] = 1e-3 * std::sin(1.0 + g);
    state.vy[g] = 1e-3 * std::cos(2.0 + g);
    state.omega[g] = 1e-3 * std::sin(3.0 * g);
  }
  state.velocity_gradient << -1e-3, 2e-4, -3e-4, 5e-4;
  auto evaluate = [&](ContactKernel kernel) {
    KernelScope scope(kernel);
    Rev rev(state);
    return std::make_tuple(rev.force_x(), rev.force_y(), rev.torque(), rev.contact_stress(),
                           rev.touching_contacts());
  };
  const auto scalar = evaluate(ContactKernel::scalar);
  const auto vector = evaluate(ContactKernel::avx512);
  REQUIRE(std::get<4>(scalar) > 0);
  REQUIRE(std::get<0>(scalar) == std::get<0>(vector));
  REQUIRE(std::get<1>(scalar) == std::get<1>(vector));
  REQUIRE(std::get<2>(scalar) == std::get<2>(vector));
  REQUIRE(std::get<3>(scalar) == std::get<3>(vector));
  REQUIRE(std::get<4>(scalar) == std::get<4>(vector));
}

TEST_CASE("contact kernel choice: names, refusals, automatic resolution", "[kernel]") {
  CHECK(contact_kernel_from_string("scalar", "test") == ContactKernel::scalar);
  CHECK(contact_kernel_from_string("avx512", "test") == ContactKernel::avx512);
  CHECK(contact_kernel_from_string("automatic", "test") == ContactKernel::automatic);
  CHECK_THROWS_WITH(contact_kernel_from_string("sse", "--kernel"),
                    Catch::Contains("--kernel") && Catch::Contains("'sse'") &&
                        Catch::Contains("automatic, scalar or avx512"));
  {
    KernelScope scope(ContactKernel::scalar);
    CHECK(active_contact_kernel() == ContactKernel::scalar);
  }
  set_contact_kernel(ContactKernel::automatic);
  CHECK(active_contact_kernel() ==
        (avx512_contact_kernel_available() ? ContactKernel::avx512 : ContactKernel::scalar));
  if (!avx512_contact_kernel_available())
    CHECK_THROWS_WITH(set_contact_kernel(ContactKernel::avx512), Catch::Contains("AVX-512F"));
  for (ContactKernel k : {ContactKernel::automatic, ContactKernel::scalar, ContactKernel::avx512})
    CHECK(contact_kernel_from_string(to_string(k), "round trip") == k);
}

TEST_CASE("kick and drift: the dispatched clone gives the baseline loop's bits", "[kernel]") {
  // grain_motion.cpp runs an AVX-512 clone where the CPU has one; these loops are the
  // baseline (this file is compiled for plain x86-64, without FMA), written out again.
  const std::size_t n = 403;  // not a multiple of the vector width
  std::vector<double> fx(n), fy(n), tq(n), inv_m(n), inv_i(n), vx(n), vy(n), om(n), sx(n), sy(n);
  for (std::size_t g = 0; g < n; ++g) {
    fx[g] = std::sin(0.3 * g);
    fy[g] = std::cos(0.7 * g);
    tq[g] = std::sin(1.1 * g + 0.2);
    inv_m[g] = 1.0 / (0.5 + 0.001 * g);
    inv_i[g] = 3.0 / (0.1 + 0.002 * g);
    vx[g] = 0.01 * std::cos(0.9 * g);
    vy[g] = 0.01 * std::sin(1.3 * g);
    om[g] = 0.02 * std::cos(0.4 * g);
    sx[g] = std::fmod(0.618 * g, 1.0);
    sy[g] = g % 50 == 0 ? 0.0 : std::fmod(0.414 * g, 1.0);  // some at the wrap
  }
  std::vector<double> vx_ref = vx, vy_ref = vy, om_ref = om, sx_ref = sx, sy_ref = sy;
  const double dt = 0.0021573621250618878;
  const double m00 = 0.9 * dt, m01 = 0.1 * dt, m10 = -0.2 * dt, m11 = 1.1 * dt;
  detail::kick(n, dt, fx.data(), fy.data(), tq.data(), inv_m.data(), inv_i.data(), vx.data(),
               vy.data(), om.data());
  const double speed2 =
      detail::drift(n, m00, m01, m10, m11, vx.data(), vy.data(), sx.data(), sy.data());
  double speed2_ref = 0.0;
  for (std::size_t g = 0; g < n; ++g) {
    vx_ref[g] += dt * fx[g] * inv_m[g];
    vy_ref[g] += dt * fy[g] * inv_m[g];
    om_ref[g] += dt * tq[g] * inv_i[g];
    sx_ref[g] = detail::wrap_unit(sx_ref[g] + m00 * vx_ref[g] + m01 * vy_ref[g]);
    sy_ref[g] = detail::wrap_unit(sy_ref[g] + m10 * vx_ref[g] + m11 * vy_ref[g]);
    speed2_ref = std::max(speed2_ref, vx_ref[g] * vx_ref[g] + vy_ref[g] * vy_ref[g]);
  }
  REQUIRE(vx == vx_ref);
  REQUIRE(vy == vy_ref);
  REQUIRE(om == om_ref);
  REQUIRE(sx == sx_ref);
  REQUIRE(sy == sy_ref);
  REQUIRE(speed2 == speed2_ref);
}
