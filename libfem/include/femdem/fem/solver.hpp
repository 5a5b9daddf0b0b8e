#pragma once
// Quasi-static Newton-Raphson solver: assembly, SparseLU with METIS ordering, line search,
// step cutting, reactions.
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "femdem/fem/formulation.hpp"
#include "femdem/fem/loads.hpp"
#include "femdem/fem/material.hpp"
#include "femdem/fem/mesh.hpp"

namespace femdem::fem {

/// When the tangent is recomputed and refactorized.
enum class NewtonStrategy {
  full,      ///< every iteration
  modified,  ///< first iteration of every increment
  initial    ///< first iteration of the stage's first increment only
};
NewtonStrategy newton_strategy_from_string(const std::string& name);
std::string to_string(NewtonStrategy s);

/// Fill-reducing ordering of the sparse LU factorization.
enum class SparseOrdering {
  metis,       ///< METIS_NodeND nested dissection applied as a renumbering of the free DOFs
  eigen_metis  ///< Eigen::MetisOrdering<int> inside SparseLU (kept for comparison: far more fill)
};

struct IterationReport;

struct NewtonOptions {
  NewtonStrategy strategy = NewtonStrategy::full;
  SparseOrdering ordering = SparseOrdering::metis;
  double residual_tolerance = 1e-8;  ///< ||R_free|| <= tol * max(||f_int||, ||f_ext||)
  /// or ||R_free|| <= this x stress_scale x L (with stress_scale > 0), or <= this as a force
  /// (stress_scale = 0, the default: the caller's units).
  double absolute_tolerance = 1e-12;
  /// The stress unit of the problem (> 0, e.g. the confining stress or Young's modulus), which
  /// makes absolute_tolerance dimensionless: the bound is then absolute_tolerance x stress_scale
  /// x L x 1, with L the largest side of the mesh's bounding box and a unit thickness, so that
  /// scaling the stresses of a problem scales nothing but its units. 0: a force.
  double stress_scale = 0.0;
  double energy_tolerance = 0.0;  ///< if > 0: also |du.R| <= tol * |du0.R0|
  int max_iterations = 25;
  bool line_search = true;
  int line_search_max = 6;          ///< halvings of the step
  double cut_factor = 0.5;          ///< dt *= cut_factor on divergence
  double grow_factor = 1.5;         ///< dt *= grow_factor after an easy increment
  int easy_iterations = 4;          ///< an increment with at most this many is easy
  double min_step_fraction = 1e-4;  ///< smallest dt relative to the nominal one
  /// A trial step whose |R| / reference is at most this is taken without halving even if |R|
  /// grew (0: every trial must not increase |R|). For a noisy material response (the DEM REV):
  /// near its noise floor whether |R| falls is chance, and each halving is one more evaluation
  /// of every material point; the line search then only guards against the large growth of a
  /// diverging correction. Set it at or below stall_accept, where the cycling policy takes over.
  double line_search_floor = 0.0;
  /// Cycling policy (0: off): an attempt whose |R| has not fallen below stall_decrease times its
  /// best value of the attempt for stall_iterations consecutive iterations is cycling — with a
  /// noisy material response (the DEM REV) Newton can wander at the noise level forever — and
  /// stops at once (AttemptFailure::cycling): the step is cut as for any failed attempt, without
  /// waiting for max_iterations.
  int stall_iterations = 0;
  double stall_decrease = 0.9;
  /// With the cycling policy on: a cycling attempt whose |R| / reference is at most this is
  /// accepted at its noise floor instead of cut (0: never). The increment report says so
  /// (IncrementReport::accepted_at_floor).
  double stall_accept = 0.0;
  /// With the cycling policy on (0: stall_iterations for every increment): the window of the
  /// increment that follows one accepted at the noise floor. There the floor is known to be
  /// reached, and the iterations that creep down by a few per cent each (a linearly converging
  /// tangent against a noisy response) are evaluations of every material point that change the
  /// solution by less than the noise. The window goes back to stall_iterations after an
  /// increment that converged to the tolerance. Resets at the start of a stage.
  int stall_iterations_at_floor = 0;
  /// Anderson acceleration of the corrections within an increment attempt (0: off): each
  /// correction is combined with the last `anderson_depth` ones (anderson_accelerator.hpp), at
  /// no extra material evaluation. For tangents that are not the consistent one (the REV's
  /// elastic tangent, the modified and initial strategies), whose Newton converges linearly.
  /// Off in path-controlled increments (the bordered system's tau is not part of the history);
  /// the history restarts whenever the line search shortens a step.
  int anderson_depth = 0;
  std::ostream* log = nullptr;  ///< per-iteration report if set
  /// Called after each Newton iteration (also the converged or the last one) with its report.
  std::function<void(const IterationReport&)> on_iteration;
};

/// One Newton iteration: norms of the residual on free DOFs before the update, the energy
/// |du.R| of the update and the line-search step taken.
struct IterationReport {
  int iteration = 0;
  double residual_norm = 0.0;
  double reference_force = 0.0;
  double max_residual = 0.0;  ///< largest |component| of the free residual (a nodal force)
  double energy_norm = 0.0;
  double step = 1.0;
  /// Anderson acceleration changed this iteration's correction (NewtonOptions::anderson_depth).
  bool accelerated = false;
  /// Wall-clock seconds spent on this iteration's assembly (material + element loops),
  /// factorization (0 when the previous one was reused) and triangular solves.
  /// analysis_seconds: the symbolic analysis (METIS ordering), done once per stage.
  double assembly_seconds = 0.0, analysis_seconds = 0.0, factorization_seconds = 0.0,
         solve_seconds = 0.0;
};

struct IncrementReport {
  int increment = 0;  ///< converged increments so far, over all stages
  double time = 0.0, dt = 0.0;
  int iterations = 0;
  int cuts = 0;  ///< failed attempts before this one converged
  /// Accepted by the cycling policy at |R| / reference <= stall_accept, not at the tolerance.
  bool accepted_at_floor = false;
  /// Path following (Stage::path_following): this increment was set by the constraint, with
  /// control increment `control_increment`; dt is then the resulting change of tau, which may be
  /// negative (a snap-back).
  bool path_controlled = false;
  double control_increment = 0.0;
  std::vector<IterationReport> history;
};

/// Everything the solver's future depends on, for checkpoints and restarts (docs/restart.md).
/// Taken with StaticSolver::state() between increments (e.g. in the increment callback) and
/// given to set_state() of a solver built from the same mesh, materials, options and
/// formulation, the next run_stage() with the same stage continues exactly where the first
/// solver was: same increments, same step sizes, same Newton iterations, same numbers.
struct SolverState {
  double time = 0.0;
  int increments = 0;                        ///< converged increments over all stages
  Eigen::VectorXd solution, reaction_force;  ///< every unknown (solution() layout); f_int - f_ext
  std::vector<Mat2> F, P;                    ///< converged, every Gauss point
  /// MaterialModel::save_state() of each assignment, in constructor order.
  std::vector<std::vector<double>> material_states;
  /// Progress inside a stage; stage_name empty: taken outside run_stage.
  std::string stage_name;
  double stage_time = 0.0;               ///< tau reached in the stage
  double next_dt = 0.0;                  ///< the step-size control's next increment
  int cuts = 0;                          ///< failed attempts since the last converged increment
  Eigen::VectorXd stage_start_solution;  ///< the solution when the stage began (prescribed bases)
  Eigen::VectorXd predictor_du;          ///< the last converged increment (the predictor)
  double predictor_dt = 0.0;             ///< its change of tau (0: no predictor; < 0: snap-back)
  /// Path following: the nominal and the next control increment (0: not yet set), whether the
  /// stage's end is being approached at fixed tau, converged increments in the stage.
  double path_nominal = 0.0, path_next = 0.0;
  bool path_ending = false;
  int stage_increments = 0;
  /// The last converged increment was accepted at the noise floor (stall_iterations_at_floor).
  bool last_accepted_at_floor = false;
  /// NewtonStrategy::initial only: the values of the matrix factorized at the stage's first
  /// iteration, reused by every later increment (empty otherwise).
  std::vector<double> factorized_tangent;
};

/// Why one increment attempt failed (the solver then cuts the step).
enum class AttemptFailure {
  max_iterations,        ///< max_iterations reached without convergence
  cycling,               ///< no decrease of |R| for stall_iterations iterations (cycling policy)
  residual_growing,      ///< |R| grew by 1e10 over the first iteration's
  non_finite,            ///< non-finite residual or Newton correction
  line_search_failed,    ///< no trial of the line search could be evaluated
  factorization_failed,  ///< the tangent could not be factorized (singular)
  material_failure       ///< a material threw EvaluationFailure at the attempt's start
};
std::string to_string(AttemptFailure reason);

/// One failed attempt of the increment that could not be completed.
struct FailedAttempt {
  double dt = 0.0;  ///< the step tried
  AttemptFailure reason = AttemptFailure::max_iterations;
  int iterations = 0;              ///< Newton iterations done (corrections solved)
  double residual_ratio = 0.0;     ///< the last |R|/ref of the attempt (NaN if none was computed)
  std::string message;             ///< the material's message, or what failed, in words
  std::size_t flagged_points = 0;  ///< Gauss points with a material note at the failure
};

/// A node with a large residual in the last attempt (free displacement DOFs only).
struct ResidualNode {
  int node = 0;                  ///< index into Mesh::nodes
  std::size_t node_id = 0;       ///< Mesh::node_ids (the gmsh tag)
  Vec2 position = Vec2::Zero();  ///< reference position
  Vec2 residual = Vec2::Zero();  ///< f_int - f_ext on the free components (0 on prescribed ones)
};

/// A Gauss point whose material reported trouble (MaterialModel::trial_notes()) in the last
/// attempt.
struct FlaggedPoint {
  int element = 0;               ///< index into Mesh::elements
  std::size_t element_id = 0;    ///< Element::id
  int point = 0;                 ///< Gauss point index within the element
  std::size_t global_point = 0;  ///< index in deformation_gradients() / stresses()
  Vec2 position = Vec2::Zero();  ///< reference position
  std::string material;          ///< MaterialModel::name()
  std::string note;
};

/// Why run_stage gave up: what was tried for the increment that could not be completed, and
/// where the last attempt went wrong (docs/fem.md, "Newton divergence").
struct DivergenceDiagnosis {
  std::string stage;
  double converged_time = 0.0;   ///< time of the last converged state (the solver's state now)
  double stage_time = 0.0;       ///< tau reached in the stage
  int converged_increments = 0;  ///< over all stages
  double nominal_dt = 0.0, min_dt = 0.0, cut_factor = 0.0;
  double residual_tolerance = 0.0;  ///< NewtonOptions::residual_tolerance
  double next_dt = 0.0;             ///< the cut step, below min_dt, that was not tried
  /// Every attempt of this increment, in order (the dt sequence: each cut_factor times the
  /// previous; attempts before a set_state() restart are not included).
  std::vector<FailedAttempt> attempts;
  std::vector<IterationReport> last_history;    ///< Newton iterations of the last attempt
  std::vector<ResidualNode> largest_residuals;  ///< at most 5, largest |residual| first
  std::vector<FlaggedPoint> points;             ///< the Gauss points flagged in the last attempt
  /// The increment was path-controlled: nominal_dt, min_dt, next_dt and the attempts' dt are
  /// control increments (Stage::path_following), not steps of tau.
  bool path_controlled = false;
  bool line_search = true;  ///< NewtonOptions::line_search of the run
};

/// Thrown by run_stage when the step falls below min_step_fraction of the nominal one; the
/// solver's state is then the last converged one. what() is a one-paragraph summary starting
/// "stage '<name>': no convergence at t = ...".
class DivergenceError : public Error {
 public:
  explicit DivergenceError(DivergenceDiagnosis diagnosis);
  const DivergenceDiagnosis& diagnosis() const { return *diagnosis_; }

 private:
  std::shared_ptr<const DivergenceDiagnosis> diagnosis_;  // shared: exceptions are copied
};

/// A readable multi-line account: what happened, where (nodes, Gauss points), what to change.
std::string format_diagnosis(const DivergenceDiagnosis& diagnosis);
/// The "what to change" lines of format_diagnosis: one per symptom found, the most specific
/// first (the last one always says how to restart).
std::vector<std::string> divergence_advice(const DivergenceDiagnosis& diagnosis);

/// Which material model serves a 2D physical group.
struct MaterialAssignment {
  std::string group;
  std::shared_ptr<MaterialModel> model;
};

class StaticSolver {
 public:
  /// Every 2D group of the mesh needs an assignment (Error naming the group otherwise).
  StaticSolver(const Mesh& mesh, Kinematics kinematics, std::vector<MaterialAssignment> materials,
               NewtonOptions options = {});
  /// The same with an element formulation adding extra node and element fields (null: none,
  /// identical to the constructor above). Its DOFs are numbered after the displacements.
  StaticSolver(const Mesh& mesh, Kinematics kinematics, std::vector<MaterialAssignment> materials,
               NewtonOptions options, std::shared_ptr<const ElementFormulation> formulation);
  ~StaticSolver();
  StaticSolver(const StaticSolver&) = delete;
  StaticSolver& operator=(const StaticSolver&) = delete;

  using IncrementCallback = std::function<void(const IncrementReport&)>;
  /// Runs a stage from the current state. Throws DivergenceError if the step has to be cut
  /// below min_step_fraction; the state is then the last converged one. After set_state() of a
  /// state taken inside a stage of the same name, continues that stage where it was.
  void run_stage(const Stage& stage, const IncrementCallback& on_converged = {});

  /// The converged state and the stage progress (valid between increments: in the increment
  /// callback, or after run_stage returned or threw).
  SolverState state() const;
  /// Restores a state() of a solver built the same way (Error naming what does not match).
  void set_state(const SolverState& state);

  const Mesh& mesh() const;
  Kinematics kinematics() const;
  double time() const;
  int increments() const;
  /// Nodal displacements (2 per node, x then y), converged.
  const Eigen::VectorXd& displacement() const;
  /// Reaction force: sum over the group's nodes of f_int - f_ext (converged).
  Vec2 reaction(const std::string& group) const;
  Vec2 mean_displacement(const std::string& group) const;
  /// Converged F and P at every Gauss point, element-major (element index, point index).
  const std::vector<Mat2>& deformation_gradients() const;
  const std::vector<Mat2>& stresses() const;
  /// First Gauss point of each element in the arrays above (size elements + 1).
  const std::vector<std::size_t>& point_offsets() const;
  /// Names of per-point law outputs over all materials, and their values (NaN where a
  /// material lacks the field).
  std::vector<std::string> output_names() const;
  std::vector<double> output(const std::string& field) const;
  /// Current reference position of a Gauss point (for plots).
  Vec2 point_position(std::size_t point) const;

  /// The element formulation (null if none).
  const ElementFormulation* formulation() const;
  /// Every converged unknown: the displacements (2 per node) first, then the extra fields.
  const Eigen::VectorXd& solution() const;
  /// Global index in solution() of component c of the node field of node n, or -1 if the node
  /// carries none; of component c of the element field of element e.
  int node_field_dof(int node, int c) const;
  int element_field_dof(int element, int c) const;
  /// Sets the converged values of the extra fields (e.g. a prescribed initial state in tests;
  /// the first size() - 2 n_nodes entries of `values` follow the solution() layout).
  void set_field_values(const Eigen::VectorXd& extra_values);
  /// Tangent of the internal forces with respect to every unknown (no constraint removed) at
  /// the converged state, and the internal force vector there; for verification (eigenvalues
  /// of the stiffness of a patch, residual of a prescribed field).
  void internal_force_and_tangent(Eigen::VectorXd& fint, Eigen::MatrixXd* K) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace femdem::fem
