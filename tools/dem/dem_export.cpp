// dem-export: write a prepared REV in another code's input format, for side-by-side runs.
//
// --lammps: a LAMMPS data file (atom_style sphere, dimension 2, triclinic periodic box).
// LAMMPS wants the first cell vector along x and the second in the upper half plane:
// A = (lx, 0), B = (xy, ly) with ly > 0 and |xy| <= lx / 2. The cell h (columns = cell vectors)
// is rotated by the proper rotation R that takes h.col(0) onto +x; the second vector is negated
// when det h < 0 and sheared by a multiple of A to bring the tilt into range (both leave the
// periodic lattice unchanged). Positions x = h s are rotated the same way and wrapped into the
// box; velocities are the total velocities v + L x at the written image (LAMMPS has no
// affine field), rotated;
// omega_z is unchanged by a proper rotation.
//
// Mass convention: femdem's grains have mass pi r^2 (2D density 1). LAMMPS 29Sep2021 (Debian
// 12; checked) turns read_data's density column into a mass with the 3D sphere formula
// 4/3 pi r^3 rho whatever the dimension, so the default --density-convention volume writes
// rho = 3 / (4 r) per grain, which gives mass pi r^2 exactly. --density-convention area writes
// rho = 1 (for a LAMMPS whose read_data treats a 2d density as mass per area). The LAMMPS input
// in bench/lammps/ also resets the masses with `set ... density/disc 1.0` and prints them.
#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli.hpp"
#include "output_guard.hpp"
#include "femdem/dem/atomic_file.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/rev_io.hpp"
#include "femdem/dem/rev_state.hpp"

namespace {

using namespace femdem::dem;

struct LammpsBox {
  double lx = 0, ly = 0, xy = 0;
  Eigen::Matrix2d rotation = Eigen::Matrix2d::Identity();  // R: femdem frame -> LAMMPS frame
  Eigen::Matrix2d cell = Eigen::Matrix2d::Identity();      // columns A, B in the LAMMPS frame
};

LammpsBox lammps_box(const Eigen::Matrix2d& h) {
  LammpsBox box;
  const Eigen::Vector2d a = h.col(0);
  const double a_norm = a.norm();
  if (!(a_norm > 0.0)) throw DemError("REV cell has a zero first cell vector");
  const double c = a(0) / a_norm, s = a(1) / a_norm;
  box.rotation << c, s, -s, c;  // rotation by -atan2(a_y, a_x)
  Eigen::Vector2d b = box.rotation * h.col(1);
  if (b(1) < 0.0) b = -b;  // det h < 0: -B spans the same lattice
  box.lx = a_norm;
  box.ly = b(1);
  // Bring the tilt into [-lx/2, lx/2] by B -= k A (same lattice).
  const double k = std::nearbyint(b(0) / box.lx);
  box.xy = b(0) - k * box.lx;
  box.cell << box.lx, box.xy, 0.0, box.ly;
  return box;
}

void write_lammps(const RevState& state, const std::string& source, const std::string& path,
                  bool volume_density, double z_half) {
  const std::size_t n = state.size();
  const LammpsBox box = lammps_box(state.h);
  const Eigen::Matrix2d inverse_cell = box.cell.inverse();
  const Eigen::Matrix2d& L = state.velocity_gradient;

  // Built in memory, then written whole and checked (a full disk: "PATH: cannot write: CAUSE",
  // an existing file left as it was).
  char* text = nullptr;
  std::size_t text_size = 0;
  std::FILE* out = ::open_memstream(&text, &text_size);
  if (!out) throw DemError(path + ": out of memory");
  std::fprintf(out,
               "LAMMPS data file from femdem dem-export: %s, %zu grains, step %llu, "
               "|det h| = %.17g\n\n",
               source.c_str(), n, (unsigned long long)state.steps, std::abs(state.h.determinant()));
  std::fprintf(out, "%zu atoms\n1 atom types\n\n", n);
  std::fprintf(out, "0 %.17g xlo xhi\n", box.lx);
  std::fprintf(out, "0 %.17g ylo yhi\n", box.ly);
  std::fprintf(out, "%.17g %.17g zlo zhi\n", -z_half, z_half);
  std::fprintf(out, "%.17g 0 0 xy xz yz\n\n", box.xy);

  std::fprintf(out, "Atoms # sphere\n\n");
  std::vector<Eigen::Vector2d> positions(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d x = state.h * Eigen::Vector2d(state.sx[i], state.sy[i]);
    Eigen::Vector2d f = inverse_cell * (box.rotation * x);
    for (int d = 0; d < 2; ++d) {
      f(d) -= std::floor(f(d));
      if (!(f(d) < 1.0)) f(d) = 0.0;
    }
    positions[i] = box.cell * f;
    const double r = state.radius[i];
    // mass = 4/3 pi r^3 rho (volume) or pi r^2 rho (area); both give pi r^2.
    const double density = volume_density ? 3.0 / (4.0 * r) : 1.0;
    std::fprintf(out, "%zu 1 %.17g %.17g %.17g %.17g 0\n", i + 1, 2.0 * r, density, positions[i](0),
                 positions[i](1));
  }

  // The affine velocity belongs to the image actually written: v = R (v_f + L R^T p).
  const Eigen::Matrix2d rotated_l = box.rotation * L * box.rotation.transpose();
  std::fprintf(out, "\nVelocities\n\n");
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d v =
        box.rotation * Eigen::Vector2d(state.vx[i], state.vy[i]) + rotated_l * positions[i];
    std::fprintf(out, "%zu %.17g %.17g 0 0 0 %.17g\n", i + 1, v(0), v(1), state.omega[i]);
  }
  const bool failed = std::ferror(out) != 0;
  std::fclose(out);  // text, text_size hold the whole file now
  const std::string bytes = failed || !text ? std::string() : std::string(text, text_size);
  std::free(text);
  if (failed) throw DemError(path + ": out of memory");
  write_file_atomically(path, bytes);
}

}  // namespace

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "dem-export",
      "Export an REV state to another code's input format (side-by-side benchmarks).\n"
      "--lammps writes a LAMMPS data file: atom_style sphere, 2d (z = 0), triclinic box with the\n"
      "first cell vector along x, total velocities v + L x and omega_z, mass = pi r^2.\n"
      "--lammps is written beside an existing file and renamed over it once complete; it is\n"
      "locked (FILE.lock) while the export lasts: a second export onto it stops at once, exit 1.");
  args.option("--rev", "rev.h5", "input REV state file (dem-pack, dem-run)");
  args.option("--lammps", "rev.data", "write a LAMMPS data file here");
  args.option("--density-convention", "volume|area",
              "how LAMMPS's read_data turns density into mass: volume (4/3 pi r^3 rho, the "
              "LAMMPS 29Sep2021 of Debian 12) or area (pi r^2 rho)",
              "volume");
  args.option("--z-half-thickness", "t", "the box spans z in [-t, t]", "0.5");
  args.parse(argc, argv);
  const std::string rev_path = args.required("--rev");
  if (!args.has("--lammps")) args.usage_error("nothing to write: give --lammps <rev.data>");
  const std::string convention = args.get("--density-convention");
  if (convention != "volume" && convention != "area")
    args.usage_error("--density-convention must be 'volume' or 'area', got '" + convention + "'");
  const double z_half = args.number("--z-half-thickness");
  if (!(z_half > 0.0)) args.usage_error("--z-half-thickness must be positive");
  try {
    const std::string target = args.get("--lammps");
    femdem::cli::check_output_file(target);
    const femdem::cli::OutputLock lock = femdem::cli::lock_file(target);
    const RevState state = load_rev(rev_path);
    write_lammps(state, rev_path, args.get("--lammps"), convention == "volume", z_half);
    std::printf("atoms=%zu\n", state.size());
    std::printf("time_step=%.17g\n", state.time_step);
    std::printf("skin=%.17g\n", state.skin);
    std::printf("kn=%.17g\nkt=%.17g\nmu=%.17g\ncohesion=%.17g\ndamping_ratio=%.17g\n",
                state.material.normal_stiffness, state.material.tangential_stiffness,
                state.material.friction, state.material.cohesion_force,
                state.material.damping_ratio);
    std::printf("area=%.17g\n", std::abs(state.h.determinant()));
  } catch (const std::exception& e) {
    std::cerr << "dem-export: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
