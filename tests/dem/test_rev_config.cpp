// REV YAML configuration: defaults are the paper's; errors name the file and the key.
#include <catch2/catch.hpp>

#include "femdem/dem/error.hpp"
#include "femdem/dem/rev_config.hpp"

using namespace femdem::dem;

TEST_CASE("defaults are the paper's parameters", "[config]") {
  const RevConfig c = parse_rev_config("", "empty.yaml");
  CHECK(c.n_grains == 400);
  CHECK(c.kappa == 1000.0);
  CHECK(c.p_star == 1.0);
  CHECK(c.mu == 0.5);
  CHECK(c.kt_over_kn == 1.0);
  CHECK(c.d_min_over_d_max == 0.5);
  const RevConfig back = parse_rev_config(to_yaml(c), "round-trip");
  CHECK(back.seed == c.seed);
  CHECK(back.preparation.max_steps == c.preparation.max_steps);
}

TEST_CASE("a scene states what it uses; everything else is refused clearly", "[config]") {
  const RevConfig c = parse_rev_config(
      "n_grains: 50\nmu: 0.3\npreparation:\n  inertial_number: 0.02\n", "rev.yaml");
  CHECK(c.n_grains == 50);
  CHECK(c.mu == 0.3);
  CHECK(c.preparation.inertial_number == 0.02);
  CHECK_THROWS_WITH(
      parse_rev_config("n_grain: 50\n", "rev.yaml"),
      Catch::Contains("rev.yaml") && Catch::Contains("n_grain") && Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(parse_rev_config("kappa: stiff\n", "rev.yaml"),
                    Catch::Contains("'kappa'") && Catch::Contains("a number"));
  CHECK_THROWS_WITH(parse_rev_config("mu: -1\n", "rev.yaml"), Catch::Contains("'mu'"));
  CHECK_THROWS_WITH(parse_rev_config("n_grains: 1\n", "rev.yaml"), Catch::Contains("n_grains"));
  CHECK_THROWS_WITH(parse_rev_config("kappa: .nan\n", "rev.yaml"), Catch::Contains("finite"));
  CHECK_THROWS_WITH(parse_rev_config("preparation:\n  bogus: 1\n", "rev.yaml"),
                    Catch::Contains("preparation.bogus"));
  CHECK_THROWS_WITH(parse_rev_config("[1, 2]\n", "rev.yaml"), Catch::Contains("mapping"));
  CHECK_THROWS_WITH(parse_rev_config("a: [\n", "rev.yaml"), Catch::Contains("not valid YAML"));
  CHECK_THROWS_WITH(load_rev_config("missing-file.yaml"), Catch::Contains("missing-file.yaml"));
}
