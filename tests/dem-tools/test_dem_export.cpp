// dem-export --lammps: the data file parses back to the same grains, cell and velocities.
// Runs the dem-export executable; LAMMPS is never needed.
#include <sys/wait.h>

#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_config.hpp"
#include "femdem/dem/rev_io.hpp"
#include "femdem/dem/rev_state.hpp"

namespace {

using namespace femdem::dem;
constexpr double kPi = 3.14159265358979323846;

struct DataFile {
  long atoms = -1, atom_types = -1;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, zlo = 0, zhi = 0, xy = 0, xz = 0, yz = 0;
  bool has_tilt = false;
  // Indexed by atom id - 1.
  std::vector<double> diameter, density, x, y, z, vx, vy, vz, wx, wy, wz;
  std::vector<int> type;
};

DataFile parse_data_file(const std::string& path) {
  std::ifstream in(path);
  REQUIRE(in.good());
  DataFile d;
  std::string line;
  std::getline(in, line);  // title line
  std::string section;
  std::map<long, std::vector<double>> atoms, velocities;
  while (std::getline(in, line)) {
    const std::string stripped = line.substr(0, line.find('#'));
    std::istringstream words(stripped);
    std::vector<std::string> w;
    for (std::string t; words >> t;) w.push_back(t);
    if (w.empty()) continue;
    if (w[0] == "Atoms" || w[0] == "Velocities") {
      section = w[0];
      if (w[0] == "Atoms") REQUIRE(line.find("# sphere") != std::string::npos);
      continue;
    }
    if (section.empty()) {
      if (w.size() == 2 && w[1] == "atoms")
        d.atoms = std::stol(w[0]);
      else if (w.size() == 3 && w[1] == "atom" && w[2] == "types")
        d.atom_types = std::stol(w[0]);
      else if (w.size() == 4 && w[2] == "xlo")
        d.xlo = std::stod(w[0]), d.xhi = std::stod(w[1]);
      else if (w.size() == 4 && w[2] == "ylo")
        d.ylo = std::stod(w[0]), d.yhi = std::stod(w[1]);
      else if (w.size() == 4 && w[2] == "zlo")
        d.zlo = std::stod(w[0]), d.zhi = std::stod(w[1]);
      else if (w.size() == 6 && w[3] == "xy") {
        d.xy = std::stod(w[0]), d.xz = std::stod(w[1]), d.yz = std::stod(w[2]);
        d.has_tilt = true;
      } else
        FAIL("unexpected header line: " << line);
      continue;
    }
    std::vector<double> values;
    for (std::size_t k = 1; k < w.size(); ++k) values.push_back(std::stod(w[k]));
    const long id = std::stol(w[0]);
    if (section == "Atoms") {
      REQUIRE(values.size() == 6);  // type diameter density x y z
      REQUIRE(atoms.count(id) == 0);
      atoms[id] = values;
    } else {
      REQUIRE(values.size() == 6);  // vx vy vz wx wy wz
      REQUIRE(velocities.count(id) == 0);
      velocities[id] = values;
    }
  }
  REQUIRE(d.atoms > 0);
  REQUIRE(static_cast<long>(atoms.size()) == d.atoms);
  REQUIRE(static_cast<long>(velocities.size()) == d.atoms);
  for (long id = 1; id <= d.atoms; ++id) {
    REQUIRE(atoms.count(id) == 1);
    REQUIRE(velocities.count(id) == 1);
    const auto& a = atoms[id];
    const auto& v = velocities[id];
    d.type.push_back(static_cast<int>(a[0]));
    d.diameter.push_back(a[1]);
    d.density.push_back(a[2]);
    d.x.push_back(a[3]);
    d.y.push_back(a[4]);
    d.z.push_back(a[5]);
    d.vx.push_back(v[0]);
    d.vy.push_back(v[1]);
    d.vz.push_back(v[2]);
    d.wx.push_back(v[3]);
    d.wy.push_back(v[4]);
    d.wz.push_back(v[5]);
  }
  return d;
}

// The shortest lattice image of the reduced separation ds in the cell `cell` (brute force over
// neighbouring images, so it is right however skewed the basis is).
Eigen::Vector2d minimum_image(const Eigen::Matrix2d& cell, Eigen::Vector2d ds) {
  ds(0) -= std::nearbyint(ds(0));
  ds(1) -= std::nearbyint(ds(1));
  Eigen::Vector2d best = cell * ds;
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b) {
      const Eigen::Vector2d l = cell * (ds + Eigen::Vector2d(a, b));
      if (l.squaredNorm() < best.squaredNorm()) best = l;
    }
  return best;
}

int run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

const RevState& small_rev() {
  static const RevState state = [] {
    RevConfig config;
    config.n_grains = 50;
    config.seed = 1;
    return prepare_rev(config);
  }();
  return state;
}

std::string temp_path(const std::string& name) {
  return std::string(DEM_TOOLS_TEST_DIR) + "/" + name;
}

// Export `state`, parse the file back and compare it with the state, grain by grain.
void check_export(const RevState& state, const std::string& name,
                  const std::string& convention = "volume") {
  const std::string rev_path = temp_path(name + ".h5");
  const std::string data_path = temp_path(name + ".data");
  save_rev(rev_path, state);
  std::remove(data_path.c_str());
  REQUIRE(run(std::string(DEM_EXPORT_EXE) + " --rev " + rev_path + " --lammps " + data_path +
              " --density-convention " + convention) == 0);
  const DataFile d = parse_data_file(data_path);
  const std::size_t n = state.size();

  REQUIRE(d.atoms == static_cast<long>(n));
  CHECK(d.atom_types == 1);
  REQUIRE(d.has_tilt);
  CHECK(d.xlo == 0.0);
  CHECK(d.ylo == 0.0);
  CHECK(d.zlo < 0.0);
  CHECK(d.zhi > 0.0);
  CHECK(d.xz == 0.0);
  CHECK(d.yz == 0.0);
  const double lx = d.xhi - d.xlo, ly = d.yhi - d.ylo;
  CHECK(lx > 0.0);
  CHECK(ly > 0.0);
  CHECK(std::abs(d.xy) <= 0.5 * lx * (1.0 + 1e-12));
  const double area = std::abs(state.h.determinant());
  CHECK(lx * ly == Approx(area).epsilon(1e-12));
  // Same lattice: the LAMMPS cell vectors have the lengths of a reduced basis of h's lattice
  // (the first one exactly |h.col(0)|).
  CHECK(lx == Approx(state.h.col(0).norm()).epsilon(1e-14));

  Eigen::Matrix2d box;
  box << lx, d.xy, 0.0, ly;
  const Eigen::Matrix2d box_inverse = box.inverse();
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(d.type[i] == 1);
    CHECK(d.diameter[i] == 2.0 * state.radius[i]);  // %.17g round-trips exactly
    const double r = 0.5 * d.diameter[i];
    const double mass = convention == "volume" ? 4.0 / 3.0 * kPi * r * r * r * d.density[i]
                                               : kPi * r * r * d.density[i];
    CHECK(mass == Approx(grain_mass(state.radius[i])).epsilon(1e-14));
    CHECK(d.z[i] == 0.0);
    const Eigen::Vector2d f = box_inverse * Eigen::Vector2d(d.x[i], d.y[i]);
    CHECK(f(0) >= -1e-12);
    CHECK(f(0) < 1.0 + 1e-12);
    CHECK(f(1) >= -1e-12);
    CHECK(f(1) < 1.0 + 1e-12);
    CHECK(d.vz[i] == 0.0);
    CHECK(d.wx[i] == 0.0);
    CHECK(d.wy[i] == 0.0);
    CHECK(d.wz[i] == state.omega[i]);
  }

  // Geometry: every neighbour pair has the same minimum-image distance in both cells.
  auto lammps_branch = [&](std::size_t i, std::size_t j) {
    return minimum_image(box, box_inverse * Eigen::Vector2d(d.x[j] - d.x[i], d.y[j] - d.y[i]));
  };
  REQUIRE(!state.pair_first.empty());
  for (std::size_t k = 0; k < state.pair_first.size(); ++k) {
    const std::uint32_t i = state.pair_first[k], j = state.pair_second[k];
    const Eigen::Vector2d ds(state.sx[j] - state.sx[i], state.sy[j] - state.sy[i]);
    const double femdem = minimum_image(state.h, ds).norm();
    CHECK(lammps_branch(i, j).norm() == Approx(femdem).epsilon(1e-10));
  }
  // The rotation: the same angle between the first two branch vectors, orientation kept.
  {
    const std::uint32_t i = state.pair_first[0], j = state.pair_second[0];
    const std::uint32_t k = state.pair_first[1], l = state.pair_second[1];
    auto femdem_branch = [&](std::uint32_t a, std::uint32_t b) {
      return minimum_image(state.h,
                           Eigen::Vector2d(state.sx[b] - state.sx[a], state.sy[b] - state.sy[a]));
    };
    const Eigen::Vector2d a = femdem_branch(i, j), b = femdem_branch(k, l);
    const Eigen::Vector2d p = lammps_branch(i, j), q = lammps_branch(k, l);
    CHECK(a.dot(b) == Approx(p.dot(q)).margin(1e-10));
    CHECK(a(0) * b(1) - a(1) * b(0) == Approx(p(0) * q(1) - p(1) * q(0)).margin(1e-10));
  }
  // Velocities: total velocity = rotated fluctuation + affine field at the written position.
  const Eigen::Vector2d a = state.h.col(0) / state.h.col(0).norm();
  Eigen::Matrix2d rotation;
  rotation << a(0), a(1), -a(1), a(0);
  const Eigen::Matrix2d rotated_l = rotation * state.velocity_gradient * rotation.transpose();
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d fluctuation =
        Eigen::Vector2d(d.vx[i], d.vy[i]) - rotated_l * Eigen::Vector2d(d.x[i], d.y[i]);
    const Eigen::Vector2d expected = rotation * Eigen::Vector2d(state.vx[i], state.vy[i]);
    CHECK((fluctuation - expected).norm() <= 1e-12 * (1.0 + expected.norm()) + 1e-12);
  }
}

}  // namespace

TEST_CASE("dem-export --lammps writes the prepared REV", "[dem-export]") {
  const RevState& state = small_rev();
  REQUIRE(state.size() == 50);
  check_export(state, "export_prepared");
  check_export(state, "export_prepared_area", "area");
}

TEST_CASE("dem-export --lammps handles rotated and skewed cells", "[dem-export]") {
  RevState state = small_rev();
  // Nonzero velocities and velocity gradient, so the affine part is exercised.
  for (std::size_t i = 0; i < state.size(); ++i) {
    state.vx[i] = 1e-3 * std::sin(1.0 + i);
    state.vy[i] = 1e-3 * std::cos(2.0 + i);
    state.omega[i] = 1e-3 * std::sin(3.0 * i);
  }
  state.velocity_gradient << -1e-3, 2e-4, 3e-4, 5e-4;
  const double angle = 0.7;
  Eigen::Matrix2d rotation;
  rotation << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const Eigen::Matrix2d h0 = state.h;

  SECTION("rotated") {
    state.h = rotation * h0;
    check_export(state, "export_rotated");
  }
  SECTION("rotated by more than a right angle") {
    Eigen::Matrix2d turn;
    turn << std::cos(2.5), -std::sin(2.5), std::sin(2.5), std::cos(2.5);
    state.h = turn * h0;
    check_export(state, "export_turned");
  }
  SECTION("skewed beyond half a cell (tilt brought into range)") {
    Eigen::Matrix2d shear;
    shear << 1.0, 0.8, 0.0, 1.0;  // a.b / |a|^2 = 0.8: LAMMPS needs |xy| <= lx/2
    state.h = rotation * h0 * shear;
    check_export(state, "export_skewed");
  }
}

TEST_CASE("dem-export refuses bad usage and bad input", "[dem-export]") {
  const std::string exe = DEM_EXPORT_EXE;
  CHECK(run(exe + " --help") == 0);
  CHECK(run(exe + " --lammps " + temp_path("x.data")) == 2);           // no --rev
  CHECK(run(exe + " --rev " + temp_path("export_prepared.h5")) == 2);  // nothing to write
  CHECK(run(exe + " --bogus") == 2);
  CHECK(run(exe + " --rev " + temp_path("does_not_exist.h5") + " --lammps " +
            temp_path("x.data")) == 1);
}
