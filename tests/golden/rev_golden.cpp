// Golden table of the homogenized response of a small REV: the stress and the tangents of
// couple::evaluate_rev_point at a few F, from a REV prepared from a fixed seed.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "golden_tables.hpp"

namespace femdem::golden {
namespace {

dem::RevConfig rev_config() {
  dem::RevConfig config;
  config.n_grains = 40;
  config.seed = 27;
  return config;
}

couple::RevLawOptions law_options(couple::TangentKind kind) {
  couple::RevLawOptions o;
  o.sigma2 = 100.0;          // the physical stress unit (P and A are in it)
  o.inertial_number = 1e-2;  // few DEM steps: a check, not a physics run
  o.unbalanced_tolerance = 1e-2;
  o.kinetic_tolerance = 1e-4;
  o.max_relax_steps = 2000;
  o.tangent = kind;
  o.perturbation = 1e-4;
  o.threads = 1;
  return o;
}

struct Case {
  std::string name;
  Eigen::Matrix2d F;
};

std::vector<Case> cases() {
  Eigen::Matrix2d stretch, shear, compression;
  stretch << 1.0 + 2e-4, 0.0, 0.0, 1.0;        // small lateral stretch (the bonds in tension)
  shear << 1.0, 5e-4, 0.0, 1.0;                // simple shear
  compression << 1.0 - 1.5e-2, 0.0, 0.0, 1.0;  // 1.5 % axial compression: bonds break
  return {{"stretch", stretch}, {"shear", shear}, {"compression-breakage", compression}};
}

std::vector<std::string> numbers(const Eigen::MatrixXd& m) {
  std::vector<std::string> out;
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) out.push_back(number(m(i, j)));
  return out;
}

}  // namespace

Table rev_homogenized_table() {
  Table t;
  t.name = "rev_homogenized";
  const dem::RevConfig config = rev_config();
  t.description =
      "Homogenized response of a small REV: couple::evaluate_rev_point from the REV that\n"
      "dem::prepare_rev gives for n_grains = " +
      std::to_string(config.n_grains) + ", seed = " + std::to_string(config.seed) +
      " (all other keys the defaults), driven to F at inertial\n"
      "number 1e-2, relaxed (unbalanced 1e-2, kinetic 1e-4, at most 2000 steps), sigma2 = 100,\n"
      "perturbation step 1e-4, frame = I. For each F and tangent kind: P (first Piola, row-major\n"
      "P11 P12 P21 P22), sigma (Cauchy), A = dP/dF (Mat4 row-major, index 2i+J, 2k+L), and the\n"
      "REV's cemented fraction, coordination, relaxation and DEM steps.";
  t.columns =
      "rev CASE KIND P : 4 values | sigma : 4 | A : 16 | state : cemented_fraction "
      "coordination relax_steps dem_steps | reference : the prepared REV's cemented fraction, "
      "coordination, packing, sigma (4)";
  // The preparation and the drives are thousands of DEM steps of a chaotic system: a change of
  // one ulp anywhere grows to ~1e-6 of the stress within them, so the check holds only for the
  // bits the default build gives (the same on every machine and with both contact kernels,
  // docs/dem.md). 1e-10 of the row's largest entry is far below that growth and far above the
  // printing's 17 digits.
  t.tolerance = {1e-10, 0.0, true,
                 "the default build is bitwise reproducible (both kernels); any change of the "
                 "arithmetic grows chaotically to ~1e-6 within the drive, so the check is of bits, "
                 "with 1e-10 of the row's largest entry as margin for printing"};
  dem::PreparationReport report;
  const dem::RevState rev = dem::prepare_rev(config, &report);
  const dem::Rev reference(rev);
  const dem::RevMeasures m = dem::measure(reference);
  std::vector<std::string> ref = {number(m.cemented_fraction), number(m.coordination),
                                  number(m.packing_fraction)};
  for (const auto& v : numbers(m.stress)) ref.push_back(v);
  t.add("rev prepared reference", ref);
  for (const Case& c : cases())
    for (auto kind : {couple::TangentKind::elastic, couple::TangentKind::condensed,
                      couple::TangentKind::perturbation}) {
      const couple::PointResult r =
          couple::evaluate_rev_point(rev, c.F, true, law_options(kind), nullptr);
      const std::string label = "rev " + c.name + " " + couple::to_string(kind);
      if (!r.failure.empty()) {
        t.add(label + " failure", {r.failure});
        continue;
      }
      t.add(label + " P", numbers(r.P));
      t.add(label + " sigma", numbers(r.sigma));
      t.add(label + " A", numbers(r.A));
      t.add(label + " state", {number(r.cemented_fraction), number(r.coordination),
                               integer(static_cast<long long>(r.relax_steps)),
                               integer(static_cast<long long>(r.dem_steps))});
    }
  return t;
}

}  // namespace femdem::golden
