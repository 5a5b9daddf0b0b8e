// dem-run: load paths on a prepared REV (biaxial, isotropic, simple shear, or a piecewise-linear
// F path from YAML), writing a CSV time series and the final REV state.
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli.hpp"
#include "femdem/dem/atomic_file.hpp"
#include "output_guard.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/load_path.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/rev.hpp"
#include "femdem/dem/rev_io.hpp"
#include "femdem/dem/yaml_check.hpp"

namespace {

using namespace femdem::dem;

// Reported quantities (docs/formats.md): strains compression positive (eps = I - F, symmetric
// part), stresses compression positive in units of sigma2 (REV units, sigma2 = 1).
class CsvWriter {
 public:
  explicit CsvWriter(const std::string& path) : path_(path) {
    text_ =
        "eps11,eps22,eps12,epsv,sig11,sig22,sig12,q_over_s2,p_over_s2,coordination,"
        "coordination_without_rattlers,cemented_fraction,sliding_fraction,kinetic_ratio,"
        "unbalanced_force_ratio,inertial_number,energy_balance_error,work_on_cell,"
        "friction_dissipated,damping_dissipated,breakage_released,kinetic_energy,"
        "potential_energy,dem_steps,wall_s\n";
  }
  void write(const Rev& rev, double wall) {
    const RevMeasures m = measure(rev, 18);
    const Eigen::Matrix2d& F = m.deformation_gradient;
    const Eigen::Matrix2d& s = m.stress;
    const EnergyLedger& e = rev.state().energy;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g,%.4g,"
                  "%.4g,%.9g,%.9g,%.9g,%.9g,%.6g,%.9g,%llu,%.3f\n",
                  1.0 - F(0, 0), 1.0 - F(1, 1), -0.5 * (F(0, 1) + F(1, 0)), 1.0 - F.determinant(),
                  -s(0, 0), -s(1, 1), -0.5 * (s(0, 1) + s(1, 0)), -s(0, 0) + s(1, 1), m.pressure,
                  m.coordination, m.coordination_without_rattlers, m.cemented_fraction,
                  m.sliding_fraction, m.kinetic_ratio, m.unbalanced_force_ratio, m.inertial_number,
                  m.energy_balance_error, e.work_on_cell, e.friction_dissipated,
                  e.damping_dissipated, e.breakage_released, m.kinetic_energy, m.potential_energy,
                  (unsigned long long)rev.state().steps, wall);
    text_ += line;
  }
  // Replaces path by the complete file, written whole and checked (a full disk: "PATH: cannot
  // write: CAUSE", PATH left as it was): the last step, once every other output is in place.
  void commit() const { write_file_atomically(path_, text_); }

 private:
  std::string path_, text_;
};

std::vector<Eigen::Matrix2d> load_f_path(const std::string& path) {
  // yaml-cpp throws a stream error on a directory, and leaks its read buffer when it does.
  if (std::filesystem::is_directory(path))
    throw DemError(path + ": is a directory, not a YAML F path");
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw DemError(path + ": cannot read YAML F path: " + e.what());
  }
  femdem::dem::check_yaml_file(path);  // duplicate keys, more than one document
  if (!root.IsMap() || !root["F"] || !root["F"].IsSequence())
    throw DemError(path +
                   ": key 'F': expected a list of deformation gradients "
                   "[F11, F12, F21, F22] (the path starts from the REV's current F)");
  for (const auto& entry : root)
    if (entry.first.as<std::string>() != "F")
      throw DemError(path + ": key '" + entry.first.as<std::string>() +
                     "': unknown key (known: F)");
  std::vector<Eigen::Matrix2d> points;
  std::size_t index = 0;
  for (const auto& node : root["F"]) {
    const std::string where = path + ": key 'F[" + std::to_string(index++) + "]'";
    if (!node.IsSequence() || node.size() != 4)
      throw DemError(where + ": expected [F11, F12, F21, F22]");
    Eigen::Matrix2d f;
    try {
      f << node[0].as<double>(), node[1].as<double>(), node[2].as<double>(), node[3].as<double>();
    } catch (const YAML::Exception&) {
      throw DemError(where + ": expected four numbers");
    }
    if (!f.allFinite() || f.determinant() <= 0.0)
      throw DemError(where + ": expected finite numbers with det F > 0");
    points.push_back(f);
  }
  if (points.empty()) throw DemError(path + ": key 'F': the list is empty");
  return points;
}

}  // namespace

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "dem-run",
      "Load a prepared REV along a path and record its response.\n"
      "  biaxial:   imposed axial compression rate, sigma22 = -sigma2, sigma12 = 0, no spin\n"
      "  isotropic: imposed equal compression rates on both axes\n"
      "  shear:     simple shear L21 = rate (horizontal velocity grows upwards), sigma11 = "
      "-sigma2\n"
      "  FILE.yaml: piecewise-linear deformation gradient, key F: [[F11,F12,F21,F22], ...]\n"
      "The rate is the inertial number I (REV units: strain rate = I); --strain is the axial\n"
      "strain (biaxial, isotropic) or the shear strain gamma (shear).\n"
      "Both outputs are checked writable before the run, written beside existing files and\n"
      "renamed over them once the run has its results (--out first, then --csv); each is locked\n"
      "(FILE.lock) while the run lasts: a second run onto it stops at once, exit 1.");
  args.option("--rev", "rev.h5", "prepared REV state (dem-pack)");
  args.option("--path", "name|file.yaml", "loading path", "biaxial");
  args.option("--strain", "x", "final strain of the path", "0.1");
  args.option("--inertial-number", "I", "loading rate as an inertial number", "1e-3");
  args.option("--output-every", "x", "strain between CSV lines", "0.001");
  args.option("--servo-periods", "x",
              "closed-loop time constant of the stress servo, in elastic wave periods", "0.1");
  args.option("--time-step-scale", "x",
              "multiply the REV's time step (convergence studies on the same packing)", "1");
  args.option("--out", "run.h5", "final REV state");
  args.option("--csv", "run.csv", "time series (columns in docs/formats.md)");
  args.logging_options();
  args.parse(argc, argv);
  // Progress on stderr: the strain reached, elapsed time and time left (progress.hpp).
  femdem::cli::Progress progress("dem-run", args.log_level());
  try {
    // Every output checked and locked before any work: a run that cannot write its results
    // stops here, having replaced nothing.
    std::vector<femdem::cli::OutputLock> locks;
    for (const char* option : {"--out", "--csv"})
      if (args.has(option)) femdem::cli::check_output_file(args.get(option));
    if (args.has("--out") && args.has("--csv") &&
        std::filesystem::weakly_canonical(args.get("--out")) ==
            std::filesystem::weakly_canonical(args.get("--csv")))
      args.usage_error("--out and --csv name the same file");
    for (const char* option : {"--out", "--csv"})
      if (args.has(option)) locks.push_back(femdem::cli::lock_file(args.get(option)));
    RevState initial = load_rev(args.required("--rev"));
    const double dt_scale = args.number("--time-step-scale");
    if (!(dt_scale > 0.0 && dt_scale <= 2.0))
      args.usage_error("--time-step-scale must be in (0, 2]");
    initial.time_step *= dt_scale;
    Rev rev(initial);
    // The kinetic energy synchronized to the positions depends on the time step (v + dt F/2m):
    // a scaled step moves the ledger's origin, so the ledger restarts here.
    if (dt_scale != 1.0) rev.reset_energy_ledger();
    const std::string path_name = args.get("--path");
    const double strain = args.number("--strain");
    const double inertial = args.number("--inertial-number");
    const double every = args.number("--output-every");
    if (!(inertial > 0.0 && inertial <= 0.1))
      args.usage_error("--inertial-number must be in (0, 0.1]");
    if (!(every > 0.0)) args.usage_error("--output-every must be positive");
    if (!(strain >= 0.0 && strain < 5.0)) args.usage_error("--strain must be in [0, 5)");
    const auto start = std::chrono::steady_clock::now();
    auto wall = [&] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };
    std::unique_ptr<CsvWriter> csv;
    if (args.has("--csv")) csv = std::make_unique<CsvWriter>(args.get("--csv"));
    const bool named_path =
        path_name == "biaxial" || path_name == "isotropic" || path_name == "shear";
    if (named_path) progress.set_total(strain, "strain");
    int outputs = 0;
    double next_line = 0.1;  // a plain log line every 10 % of the path
    auto observe = [&](const Rev& r) {
      if (csv) csv->write(r, wall());
      ++outputs;
      if (!named_path) {
        progress.set_done(outputs);
        return;
      }
      const double reached = path_strain(r, path_kind(path_name));
      if (strain > 0 && reached >= next_line * strain - 1e-12) {
        char line[128];
        std::snprintf(line, sizeof line, "strain %.4g of %.4g, %llu DEM steps", reached, strain,
                      (unsigned long long)r.state().steps);
        progress.step_done(reached, line);
        while (next_line * strain <= reached + 1e-12) next_line += 0.1;
      } else {
        progress.set_done(reached);
      }
    };
    if (named_path) {
      PathOptions options;
      options.rate = inertial;  // a = 1, rho = 1, sigma2 = 1: strain rate = inertial number
      options.final_strain = strain;
      options.output_every = every;
      options.servo_periods = args.number("--servo-periods");
      const PathReport report = run_path(rev, path_kind(path_name), options, observe);
      std::printf("stress_control_error=%.4g\nmax_stress_deviation=%.4g\n",
                  report.stress_control_error, report.max_stress_deviation);
      if (report.stress_control_error > kStressControlWarning)
        std::cerr << "dem-run: warning: the stress-controlled components missed their target by "
                  << report.stress_control_error << " sigma2 on average (more than "
                  << kStressControlWarning
                  << "): the loading is too fast for this REV to stay at the requested stress "
                     "(inertial number x cell size not << 1, or a sudden collapse); lower "
                     "--inertial-number or use a smaller REV\n";
    } else {
      run_deformation_path(rev, load_f_path(path_name), inertial, every, observe);
    }
    progress.finish();
    if (args.has("--out")) save_rev(args.get("--out"), rev.state());
    if (csv) csv->commit();
    std::printf("dem_steps=%llu\nwall_s=%.3f\nus_per_step=%.3f\n",
                (unsigned long long)rev.state().steps, wall(),
                1e6 * wall() / std::max<double>(1.0, double(rev.state().steps)));
  } catch (const std::exception& e) {
    progress.finish();
    std::cerr << "dem-run: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
