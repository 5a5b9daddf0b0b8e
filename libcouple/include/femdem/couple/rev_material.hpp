#pragma once
// The DEM REV as a constitutive law of the FEM (docs/couple.md): one periodic REV per Gauss point.
//
// For a trial F at point q: restore the REV state converged at t_n, drive the cell linearly in F
// from F_n to F_trial (h = F h0) in a REV time ||F_trial - F_n||_2 / rate (rate = inertial number,
// at least one step), relax with the cell fixed, then
//   sigma = sigma2 * (Love-Weber contact stress),  P = J sigma F^-T  (plane strain, F in-plane),
// and, if asked, a tangent A = dP/dF (elastic contact-network stiffness or finite differences).
//
// Frames: the FEM works in its (x, y) axes; the REV in its own axes (REV axis 1 is the axis the
// stand-alone biaxial test compresses). `frame` is the orthogonal Q with F_rev = Q F Q^T,
// sigma = Q^T sigma_rev Q. The biaxial driver uses the axis swap so that REV axis 1 is the FEM's
// vertical y (axis 1 is vertical, docs/formats.md).
#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <set>
#include <span>
#include <string>
#include <vector>

#include "femdem/couple/point_exchange.hpp"
#include "femdem/dem/rev.hpp"
#include "femdem/dem/rev_state.hpp"
#include "femdem/fem/material.hpp"

namespace femdem::couple {

class ThreadPool;

enum class TangentKind { elastic, perturbation, condensed };

/// How an REV answers a trial F: driven dynamically at the inertial number and relaxed (the
/// relaxation options below), or in static equilibrium (dem::deform_quasi_statically, docs/dem.md
/// "Static equilibrium": no rate, no relaxation cap; the options of the dynamic drive unused).
enum class RevSolver { dynamic, static_equilibrium };
TangentKind tangent_kind_from_string(const std::string& name);  // throws std::invalid_argument
std::string to_string(TangentKind kind);

struct RevLawOptions {
  double sigma2 = 1.0;                 ///< physical confining pressure: the REV's stress unit
  double inertial_number = 1e-3;       ///< REV strain rate (REV units: a = 1, rho = 1, sigma2 = 1)
  double unbalanced_tolerance = 1e-2;  ///< relaxation: unbalanced-force ratio
  double kinetic_tolerance = 1e-4;     ///< relaxation: kinetic / elastic energy
  std::uint64_t max_relax_steps = 20000;  ///< relaxation step cap (reached: the state is kept)
  /// If > 0, the relaxation is also capped at this many steps per DEM step of the F drive, so
  /// that a vanishing increment gets a vanishing relaxation (a continuous response at small
  /// steps, which the Newton iterations and step cutting need).
  double relax_per_deform_step = 0.0;
  TangentKind tangent =
      TangentKind::condensed;  /// the default: fewest Newton iterations (docs/couple.md)
  RevSolver solver = RevSolver::dynamic;
  double static_tolerance = 1e-6;  ///< static solver: unbalanced force and torque ratios
  double perturbation = 1e-4;      ///< |dF| of the finite-difference tangent
  int threads = 0;                 ///< 0: hardware_concurrency
  /// Largest |F_trial - F_n| component accepted (beyond: EvaluationFailure, the solver cuts the
  /// step) — guards against a wild Newton iterate driving the REV for a very long time.
  double max_increment = 0.05;
  Eigen::Matrix2d frame = Eigen::Matrix2d::Identity();  ///< F_rev = Q F Q^T
  /// DEM time step of the drive and the relaxation (0: each REV state's own, the one of its
  /// preparation). The preparation's time step is part of the packing's definition; the
  /// loading's is not (docs/studies.md: on the same packing dt x 0.5, 1, 1.5 give the same mean
  /// peak), and the DEM steps of an evaluation go as 1 / time step. femdem run sets it to
  /// law.time_step_scale x the prepared REV's, as dem-run --time-step-scale does.
  double loading_time_step = 0.0;
  /// Secant correction of the tangent (law.secant_tangent, docs/couple.md "The secant
  /// tangent"): each point's tangent gets the rank-one update that makes it reproduce the REV's
  /// own response over the increment so far (secant_corrected_tangent), where that response is
  /// stiffening along the change (not at softening points, whose secant is relaxation noise).
  bool secant_tangent = false;
  /// Reuse of an evaluation within the Newton iterations of an increment (law.reuse, docs/couple.md
  /// "Reusing a point's evaluation"). A point last evaluated at F_e, which took it from the
  /// converged (F_n, P_n) by s = F_e - F_n to P_e, is not driven again for a trial F whose change
  /// d = F - F_e has a part along s of at most reuse_along |s| and a part across s of at most
  /// reuse_across |s| (Frobenius). Its response is then P_e plus, along s, its own chord
  /// (P_e - P_n per unit of s) and, across s, its tangent: reused_response(). 0: off.
  double reuse_along = 0.0, reuse_across = 0.0;
  /// The point's evaluation before its last one as a second chord (law.reuse.previous): with
  /// F_p, P_p that evaluation, t = F_e - F_p and t_s = t less its part along s, a trial whose
  /// change d has a part along t_s of at most reuse_previous |t_s| takes that part with the slope
  /// of the chord from F_p (reused_response with two chords); only the rest of d, outside the
  /// plane of s and t, has to be within reuse_across |s|. Newton's successive corrections at a
  /// point are mostly in one direction, across s, where the tangent alone is several times too
  /// stiff. 0: off (one chord).
  double reuse_previous = 0.0;
};

/// The time step an REV is driven and relaxed with from `start` (RevLawOptions::loading_time_step
/// or, if 0, the state's own).
double loading_time_step(const dem::RevState& start, const RevLawOptions& options);

/// The REV response at one point, in REV frame and REV units.
struct PointResponse {
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();  ///< Love-Weber contact stress
  std::uint64_t relax_steps = 0, drive_steps = 0;
  double cemented_fraction = 0.0, coordination = 0.0;
};

/// The whole Gauss-point law for one point: the REV from its converged state driven to F_trial
/// (FEM frame), relaxed, measured; with the tangent if asked. Never throws: a point that cannot
/// respond has result.failure set. trial_out (if given) receives the trial REV state.
PointResult evaluate_rev_point(const dem::RevState& converged, const fem::Mat2& F_trial,
                               bool tangent, const RevLawOptions& options,
                               dem::RevState* trial_out);

/// Work done on the cell since the reference state per unit reference area, physical units.
double work_density(const dem::RevState& state, double sigma2);

/// How an REV is driven from its converged state: the duration of the deformation (the size
/// of the change over the inertial number) and the relaxation cap that follows from it.
struct DrivePlan {
  double duration = 0.0;
  std::uint64_t relax_cap = 0;
};
DrivePlan plan_drive(const dem::RevState& start, const Eigen::Matrix2d& F_target,
                     const RevLawOptions& options);
/// The DEM steps of a drive over `change` (spectral norm of F_target - F_n) at `time_step`, and
/// the relaxation cap that follows: what plan_drive and drive_rev use, and what the file
/// exchange plans its parts by (planned_point_cost).
struct DriveSteps {
  std::uint64_t drive = 1, relax_cap = 0;
};
DriveSteps drive_steps(double change, double time_step, const RevLawOptions& options);

/// Restore `start` into `rev`, drive it to F_target at `rate`, relax. Returns the response.
PointResponse drive_rev(dem::Rev& rev, const dem::RevState& start, const Eigen::Matrix2d& F_target,
                        const RevLawOptions& options);
/// The same with a given plan (the perturbation tangent drives its probes with the plan of the
/// trial they differentiate, so that the difference is that of F alone, not of the path length).
PointResponse drive_rev(dem::Rev& rev, const dem::RevState& start, const Eigen::Matrix2d& F_target,
                        const DrivePlan& plan, const RevLawOptions& options);

/// The spatial tangent of the contact network under an affine motion of the grains (no
/// relaxation, the grains turning with the continuum spin, contacts frozen), REV units:
///   d sigma_ij = c_ijkl G_kl,  G = dF F^-1 (the increment of the displacement gradient on the
///   current configuration), Mat4 index (2i+j, 2k+l). See docs/couple.md for the derivation.
Eigen::Matrix4d contact_spatial_tangent(const dem::Rev& rev);

/// The same with the grain fluctuations (displacements and spins) condensed out: the grains
/// move to the new quasi-static equilibrium at fixed contact set and sliding states (a sparse
/// solve of 3 N unknowns). Softer than the affine tangent; see docs/couple.md §2.
Eigen::Matrix4d condensed_spatial_tangent(const dem::Rev& rev);

/// A_iJkL = J F^-1_Jj F^-1_Ll (c_ijkl + sigma_ij delta_kl - sigma_il delta_jk).
Eigen::Matrix4d spatial_to_material_tangent(const Eigen::Matrix4d& c, const Eigen::Matrix2d& sigma,
                                            const Eigen::Matrix2d& F);

/// P = J sigma F^-T.
Eigen::Matrix2d first_piola(const Eigen::Matrix2d& sigma, const Eigen::Matrix2d& F);

/// The tangent A (Mat4 index (2i+J, 2k+L)) with the rank-one (Broyden) update that makes it map
/// the change s = F_trial - F_n of F to the change y = P_trial - P_n of P:
///   A' = A + (y - A s) s^T / (s : s),   so that A' s = y and A' t = A t for t : s = 0.
/// A is returned unchanged where the response is not stiffening along s (s : y <= 0, s : A s
/// <= 0) or where |s| < kSecantMinChange (RevLawOptions::secant_tangent).
Eigen::Matrix4d secant_corrected_tangent(const Eigen::Matrix4d& A, const Eigen::Matrix2d& s,
                                         const Eigen::Matrix2d& y);
/// Below this |F_trial - F_n| (Frobenius) the secant is not used: the change is then of the order
/// of the relaxation noise in P (docs/couple.md).
inline constexpr double kSecantMinChange = 1e-6;

/// Transform a 4th-order tensor stored as Mat4 by T'_abcd = Q_ai Q_bj Q_ck Q_dl T_ijkl.
Eigen::Matrix4d rotate4(const Eigen::Matrix4d& T, const Eigen::Matrix2d& Q);

/// The REV with its cohesion reduced to p_star (f_c = p_star a sigma2, REV units),
/// re-equilibrated at sigma = -I under isotropic stress control, then made the reference again
/// (F = I). Throws DemError if it does not settle within max_steps.
dem::RevState weakened(const dem::RevState& state, double p_star, std::uint64_t max_steps = 400000);

/// Flat serialization of a RevState into doubles (save_state/load_state of the material).
void append_state(const dem::RevState& state, std::vector<double>& out);
/// The number of doubles append_state writes for `state`, and the same values written into a
/// slice of exactly that length (several threads fill one buffer: the co-simulation's responses).
std::size_t serialized_state_size(const dem::RevState& state);
void write_state(const dem::RevState& state, std::span<double> out);
dem::RevState read_state(std::span<const double> data, std::size_t& offset);

/// Whether a point evaluated at F_e = F_n + s may keep that evaluation for a trial F_e + d
/// (RevLawOptions::reuse_along / reuse_across): the parts of d along and across s within
/// along |s| and across |s|. A point that has not moved (d = 0) always may.
bool reuse_allowed(const Eigen::Matrix2d& s, const Eigen::Matrix2d& d, double along, double across);
/// The response of a reused point at F_e + d: P_e + (s : d / s : s) y + A : d_across, with y =
/// P_e - P_n its change over s and d_across = d - (s : d / s : s) s (A alone where |s| <
/// kSecantMinChange).
Eigen::Matrix2d reused_response(const Eigen::Matrix2d& P_e, const Eigen::Matrix4d& A,
                                const Eigen::Matrix2d& s, const Eigen::Matrix2d& y,
                                const Eigen::Matrix2d& d);

/// A point's two last evaluations from the converged (F_n, P_n): the last at F_e (P_e), the one
/// before at F_p (P_p). s = F_e - F_n, y = P_e - P_n; t = F_e - F_p, z = P_e - P_p.
struct ReuseChords {
  Eigen::Matrix2d s, y, t, z;
};
/// d = F - F_e split on the two chords: d = along s + beside t_s + rest, with t_s the part of t
/// across s and rest across both (beside = 0 where |t_s| < kSecantMinChange: one chord).
struct ChordSplit {
  double along = 0.0, beside = 0.0;
  Eigen::Matrix2d rest = Eigen::Matrix2d::Zero();
};
ChordSplit split_on_chords(const ReuseChords& chords, const Eigen::Matrix2d& d);
/// Two-chord reuse (RevLawOptions::reuse_previous): |along| <= along_limit, |beside| <=
/// previous_limit, |rest| <= across_limit |s|.
bool reuse_allowed(const ReuseChords& chords, const Eigen::Matrix2d& d, double along_limit,
                   double across_limit, double previous_limit);
/// The response at F_e + d of the affine model through the three known points (F_n, P_n),
/// (F_p, P_p), (F_e, P_e) in the plane of s and t, and the tangent A across it:
/// P_e + along y + beside (z - c y) + A : rest, with t = c s + t_s.
Eigen::Matrix2d reused_response(const Eigen::Matrix2d& P_e, const Eigen::Matrix4d& A,
                                const ReuseChords& chords, const Eigen::Matrix2d& d);

/// One REV per Gauss point. Initial states: one REV for every point, or a list of seeds (point q
/// gets list[q % k]), plus optional weakened points (a set of point indices and their REV).
class RevMaterial final : public fem::MaterialModel {
 public:
  RevMaterial(std::vector<dem::RevState> seeds, RevLawOptions options);
  ~RevMaterial() override;
  /// Points in `weak_points` start from `weak_state` instead.
  void set_weak_points(std::set<std::size_t> weak_points, dem::RevState weak_state);

  std::string name() const override { return "dem_rev"; }
  void initialize(std::size_t n_points) override;
  std::size_t size() const override { return converged_.size(); }
  void evaluate(std::span<const fem::Mat2> F_trial, std::span<fem::Mat2> P, std::span<fem::Mat4> A,
                fem::TangentRequest tangent) override;
  void commit() override;
  std::vector<double> save_state() const override;
  void load_state(std::span<const double> data) override;
  std::vector<std::string> output_names() const override;
  void output(std::string_view field, std::span<double> values) const override;

  const RevLawOptions& options() const { return options_; }
  void set_threads(int threads);
  /// RevLawOptions::secant_tangent, switched between increments (femdem run's before_peak).
  void set_secant_tangent(bool on) { options_.secant_tangent = on; }
  /// Where the points are evaluated (default: all here). Set before the first evaluate().
  void set_exchange(std::shared_ptr<PointExchange> exchange);
  /// Called as the points of an evaluate() finish here, with (points done, points owned here);
  /// from the worker threads, one call at a time (for progress displays).
  using PointProgress = std::function<void(std::size_t done, std::size_t total)>;
  void set_point_progress(PointProgress progress) { point_progress_ = std::move(progress); }
  /// Points of the last evaluate() that misbehaved (for the solver's divergence diagnosis): a
  /// failure (its message), a relaxation stopped at max_relax_steps (not settled), a contact
  /// network fallen apart (coordination below 2). From trial_results(), so valid on every
  /// process under any exchange; not collective.
  std::vector<fem::PointNote> trial_notes() const override;
  /// Results of the last evaluate() (all points).
  const std::vector<PointResult>& trial_results() const { return trial_results_; }
  /// Converged state of point q, valid only for points evaluated in this process.
  const dem::RevState& converged_state(std::size_t q) const { return converged_[q]; }
  /// Converged states of all points, gathered from wherever they live (collective under MPI).
  std::vector<dem::RevState> gathered_states() const;
  const dem::RevState& trial_state(std::size_t q) const { return trial_[q]; }
  /// Physical Cauchy stress of the converged state of point q (FEM frame).
  const Eigen::Matrix2d& converged_cauchy(std::size_t q) const { return converged_sigma_[q]; }
  /// Totals of the last evaluate(): DEM steps of the relaxations, over all points.
  std::uint64_t last_relax_steps() const { return last_relax_steps_; }
  std::size_t evaluations() const { return evaluations_; }
  /// Points of the last evaluate() that reused their previous evaluation (reuse_along/across).
  std::size_t last_reused() const { return last_reused_; }
  /// Where evaluate() spent its time, summed over every call since construction: wall seconds
  /// of the calls (threads, the exchange with other processes or files included), and the
  /// thread seconds of the points evaluated in this process, in the DEM and in the tangent.
  struct Timing {
    double evaluate_wall_s = 0.0, dem_thread_s = 0.0, tangent_thread_s = 0.0;
    /// evaluate() calls (every Newton iterate, line-search trial and cut attempt) and the DEM
    /// steps of all points in them (every point, wherever it was evaluated: the same count for
    /// any placement). A reused point (RevLawOptions::reuse_along) adds no DEM steps; `reused`
    /// counts the point evaluations so saved.
    std::uint64_t evaluations = 0, dem_steps = 0, reused = 0;
  };
  const Timing& timing() const { return timing_; }

 private:
  void derive_converged_outputs();
  std::vector<dem::RevState> seeds_;
  std::set<std::size_t> weak_points_;
  dem::RevState weak_state_;
  RevLawOptions options_;
  std::unique_ptr<ThreadPool> pool_;
  std::vector<dem::RevState> converged_, trial_;
  std::shared_ptr<PointExchange> exchange_;
  PointProgress point_progress_;
  std::vector<PointResult> trial_results_;
  std::vector<Eigen::Matrix2d> converged_sigma_;
  // FEM-frame F and P of the converged states and the F of the last evaluation (the secant
  // tangent's s = F_trial - F_n and y = P_trial - P_n; kept for every point, wherever it lives).
  std::vector<Eigen::Matrix2d> converged_F_, converged_P_, trial_F_;
  // Per point: trial_results_ holds an evaluation from the current converged state (at
  // trial_F_), with a tangent — what RevLawOptions::reuse_along/across may reuse. Cleared whenever
  // the converged state changes (commit, load_state, initialize).
  std::vector<char> reusable_;
  // The evaluation before the last one from the same converged state (RevLawOptions::
  // reuse_previous): its F and P, and whether there is one.
  std::vector<Eigen::Matrix2d> previous_F_, previous_P_;
  std::vector<char> has_previous_;
  std::vector<double> converged_cemented_, converged_z_, converged_work_;
  std::uint64_t last_relax_steps_ = 0;
  std::size_t evaluations_ = 0, last_reused_ = 0;
  Timing timing_;
};

}  // namespace femdem::couple
