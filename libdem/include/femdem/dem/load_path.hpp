#pragma once
// Standard loading paths of an REV study, in the engineering strains the reports use.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "femdem/dem/rev.hpp"

namespace femdem::dem {

enum class PathKind {
  kBiaxial,    // imposed axial compression, sigma22 = -sigma2, sigma12 = 0, no spin
  kIsotropic,  // imposed equal compression of both axes
  kShear,      // simple shear L21 = rate, sigma11 = -sigma2, L22 = 0
};

// "biaxial", "isotropic", "shear"; throws DemError on another name.
PathKind path_kind(const std::string& name);

struct PathOptions {
  double rate = 1e-3;          // strain rate = inertial number (REV units)
  double final_strain = 0.1;   // eps11 = 1 - F11 (biaxial, isotropic) or gamma = F21 (shear)
  double output_every = 1e-3;  // strain between calls of the observer
  double servo_periods = 0.1;  // see CellControl::servo_periods
};

// How well the path held its stress-controlled components (REV units, sigma2 = 1).
struct PathReport {
  // Mean over the path (sampled every 50 steps) of the largest |sigma_c - target| among the
  // stress-controlled components: how far the REV was from the requested stress state.
  double stress_control_error = 0.0;
  // The largest such deviation at any sample (transients included).
  double max_stress_deviation = 0.0;
};

// The stress-control error beyond which a path's result is not at the requested stress state
// (the tools warn): the loading is too fast for the REV (I x cell size / a not << 1).
constexpr double kStressControlWarning = 0.05;

// The strain measure of a path: 1 - F11, or F21 for shear.
double path_strain(const Rev& rev, PathKind kind);

// Runs the path; the imposed rate is corrected every 50 steps so that the engineering strain
// grows linearly in time. `observe` is called at the start and every output_every of strain.
PathReport run_path(Rev& rev, PathKind kind, const PathOptions& options,
                    const std::function<void(const Rev&)>& observe);

// Piecewise-linear F path from the current F through `points`, at `rate` (largest component
// change per unit time); `observe` after every output_every of change.
void run_deformation_path(Rev& rev, const std::vector<Eigen::Matrix2d>& points, double rate,
                          double output_every, const std::function<void(const Rev&)>& observe);

}  // namespace femdem::dem
