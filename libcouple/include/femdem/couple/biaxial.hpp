#pragma once
// The paper's biaxial test (docs/couple.md) with the DEM REV law at every Gauss point, run
// in-process: the scene file of `femdem run` (format in docs/couple.md) and the driver loop.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "femdem/couple/checkpoint.hpp"
#include "femdem/couple/file_exchange.hpp"
#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/rev_config.hpp"
#include "femdem/fem/scene.hpp"
#include "femdem/fem/solver.hpp"

namespace femdem::couple {

/// law.secant_tangent: before_peak switches the secant off once q/sigma2 is this fraction below
/// its running maximum: past the peak, into the softening (the paper case's q falls 10 % by
/// eps11 = 1.3 %, 0.4 % after its peak), and well above the dips of q before the peak (up to
/// 5 %: 1.714 -> 1.634 at 0.3 -> 0.4 % with the secant, whose increments are accepted elsewhere
/// in the tolerance band).
inline constexpr double kSecantPeakDrop = 0.10;

struct BiaxialScene {
  std::filesystem::path file;
  // Geometry: width x height rectangle (x horizontal, y vertical = axis 1), nx x ny Q8.
  double width = 0.05, height = 0.1;
  int nx = 8, ny = 16;
  // The REV: a prepared state file, or a libdem RevConfig prepared at start-up.
  std::optional<std::filesystem::path> rev_file;
  dem::RevConfig rev_config;
  /// Distinct REVs (rev.seeds, with rev.config): one preparation per seed, point q gets
  /// seeds[q % k]; rev_config.seed is seeds[0]. Empty: one REV everywhere (the paper).
  std::vector<std::uint64_t> rev_seeds;
  // Physical confining pressure (stress units of the scene): lateral follower pressure and the
  // REV's stress unit.
  double sigma2 = 100e3;
  double axial_strain = 0.1;  ///< final eps11 = 1 - H/H0 (compression positive)
  int increments = 100;
  RevLawOptions law;  ///< inertial number, relaxation, tangent (sigma2 and frame set here)
  /// law.time_step_scale: the REVs are loaded with this times the time step of their preparation
  /// (RevLawOptions::loading_time_step, set by run_biaxial; as dem-run --time-step-scale).
  double time_step_scale = 1.0;
  /// law.secant_tangent (RevLawOptions::secant_tangent): off, on, or before_peak, on until the
  /// increment where q/sigma2 is first kSecantPeakDrop below its running maximum, then off for
  /// the rest of the run (docs/couple.md "The secant tangent").
  enum class Secant { off, on, before_peak };
  Secant secant_tangent = Secant::off;
  fem::NewtonOptions newton;
  bool log_iterations = false;
  // Imperfection: cells (i, j) (column from the left, row from the bottom, from 0) whose REVs have
  // the reduced cohesion weak_p_star (re-equilibrated at sigma2). Empty: none.
  std::vector<std::array<int, 2>> weak_cells;
  double weak_p_star = 0.5;
  int threads = 0;  ///< 0: hardware_concurrency
  /// Second-gradient regularization of the macro scale (off by default): the REV still gives
  /// the first-gradient stress (docs/second-gradient.md).
  fem::Regularization regularization;
  /// Path following of the loading stage (off by default; docs/couple.md): `lateral` controls
  /// the lateral expansion (mean x displacement of the right side minus the left's), which grows
  /// through the peak and the sliding of a band; `weak_zone` the weak zone's shortening (the
  /// driver adds its sides as node groups); `arc_length` the increment's length.
  fem::PathFollowing path_following;
};

/// Parses and validates; unknown keys and bad values throw std::runtime_error naming the file and
/// the key. Relative paths are resolved against the scene's folder.
BiaxialScene load_biaxial_scene(const std::filesystem::path& file);

struct BiaxialSummary {
  int increments = 0;
  double peak_q_over_s2 = 0.0, eps11_at_peak = 0.0;
  int newton_iterations = 0;
  double wall_s = 0.0;
};

/// Runs the scene, writing out_dir/history.csv, out_dir/gauss.csv and out_dir/rev.h5 (the REV
/// used at every point, for the stand-alone comparison). One progress line per increment to log.
/// Where the Gauss points are evaluated (docs/cosim.md); the numbers are the same everywhere.
struct Placement {
  /// File-based co-simulation: REV tools evaluate the points through exchange files.
  const FileExchangeOptions* files = nullptr;
  /// Otherwise, if set: the exchange of each material (e.g. MPI); null: in-process.
  std::function<std::shared_ptr<PointExchange>(const std::string& material)> make_exchange;
  /// false on MPI ranks other than 0: compute, but write no file and no log.
  bool write_outputs = true;
  /// If set: (Gauss points evaluated so far in this Newton iteration, all points evaluated
  /// here), as the REVs finish (for progress displays; from worker threads, one at a time).
  std::function<void(std::size_t done, std::size_t total)> point_progress;
};

/// Checkpoints, restarts and interruptions of a run (docs/restart.md).
struct RunControl {
  bool checkpoints = false;  ///< write checkpoints at all (to out_dir/checkpoints/)
  int checkpoint_every = 1;  ///< increments between checkpoints (0: only on a stop or divergence)
  /// Continue from this checkpoint (its solver state, the outputs up to its increment).
  std::optional<Checkpoint> resume;
  /// Stored in every checkpoint (a restart checks that the scene is unchanged).
  std::string scene_text, scene_path;
  /// Polled after every Newton iteration and increment; true: write a checkpoint of the last
  /// converged increment and throw RunInterrupted. Under MPI it must answer the same on every
  /// rank at the same call (reduce a local flag).
  std::function<bool()> stop_requested;
};

/// Thrown by run_biaxial when RunControl::stop_requested said so, after the checkpoint.
struct RunInterrupted : std::runtime_error {
  RunInterrupted(const std::string& what, int increment)
      : std::runtime_error(what), increment(increment) {}
  int increment;  ///< the increment the checkpoint holds
};

BiaxialSummary run_biaxial(const BiaxialScene& scene, const std::filesystem::path& out_dir,
                           std::ostream& log, const Placement& placement = {},
                           const RunControl& control = {});

/// Current area enclosed by the boundary groups bottom, right, top, left (exact for the
/// quadratic edges), for epsv = 1 - A/A0.
double boundary_area(const fem::Mesh& mesh, const Eigen::VectorXd& displacement);

}  // namespace femdem::couple
