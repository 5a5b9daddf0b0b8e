// What run_stage reports when it gives up on an increment: the summary of DivergenceError and
// the long account of format_diagnosis (docs/fem.md, "Newton divergence").
#include <algorithm>
#include <cmath>
#include <sstream>

#include "femdem/fem/solver.hpp"

namespace femdem::fem {

namespace {

// The paragraph of what(). Its first words are those of the message the solver always gave, so
// that scripts and tests matching "no convergence at t = ..." keep working.
std::string summary(const DivergenceDiagnosis& d) {
  std::ostringstream o;
  if (d.path_controlled)
    o << "stage '" << d.stage << "': no convergence after t = " << std::to_string(d.converged_time)
      << " even with the path-following control increment " << std::to_string(d.next_dt)
      << " (below min_step_fraction of the nominal one)";
  else
    o << "stage '" << d.stage
      << "': no convergence at t = " << std::to_string(d.converged_time + d.next_dt)
      << " even with dt = " << std::to_string(d.next_dt)
      << " (below min_step_fraction of the nominal increment)";
  o << "; the state stays at the last converged t = " << d.converged_time;
  if (!d.attempts.empty()) {
    const FailedAttempt& last = d.attempts.back();
    o << "; " << d.attempts.size() << " attempt" << (d.attempts.size() > 1 ? "s" : "")
      << " from dt = " << d.attempts.front().dt << " to " << last.dt << ", the last failed by "
      << to_string(last.reason);
    if (!last.message.empty()) o << " (" << last.message << ")";
  }
  if (!d.points.empty()) {
    const FlaggedPoint& p = d.points.front();
    o << "; " << d.points.size() << " Gauss point" << (d.points.size() > 1 ? "s" : "")
      << " flagged by their material, the first: element " << p.element_id << " point " << p.point
      << " ('" << p.material << "': " << p.note << ")";
  }
  o << ". See format_diagnosis() for the details and what to change.";
  return o.str();
}

bool any_note_contains(const DivergenceDiagnosis& d, const std::string& word) {
  return std::any_of(d.points.begin(), d.points.end(),
                     [&](const FlaggedPoint& p) { return p.note.find(word) != std::string::npos; });
}

bool any_attempt(const DivergenceDiagnosis& d, AttemptFailure reason) {
  return std::any_of(d.attempts.begin(), d.attempts.end(),
                     [&](const FailedAttempt& a) { return a.reason == reason; });
}

std::string vec(const Vec2& v) {
  std::ostringstream o;
  o << "(" << v.x() << ", " << v.y() << ")";
  return o.str();
}

}  // namespace

DivergenceError::DivergenceError(DivergenceDiagnosis diagnosis)
    : Error(summary(diagnosis)),
      diagnosis_(std::make_shared<const DivergenceDiagnosis>(std::move(diagnosis))) {}

std::vector<std::string> divergence_advice(const DivergenceDiagnosis& d) {
  // One line per symptom found, the most specific first.
  std::vector<std::string> advice;
  if (any_note_contains(d, "max_increment"))
    advice.push_back(
        "The DEM REV refused trial F farther than its law max_increment from the converged F "
        "(RevLawOptions::max_increment): use smaller load increments, or raise max_increment.");
  if (any_note_contains(d, "max_relax_steps"))
    advice.push_back(
        "REV relaxations did not settle within max_relax_steps: raise it (femdem: "
        "law.relaxation.max_steps) or lower the inertial number (law.inertial_number: a slower "
        "drive leaves less to relax); an unsettled REV gives a noisy stress Newton cannot "
        "converge on.");
  // The first correction of the last attempt made |R| grow and nothing cut it back: the line
  // search (off in femdem scenes by default) halves such corrections. (Measured on the paper
  // case at 1.876 %: diverged at steps of 1e-6 of the nominal one without it, went on with it.)
  if (!d.line_search && d.last_history.size() >= 2 &&
      d.last_history[1].residual_norm > d.last_history[0].residual_norm) {
    std::ostringstream line;
    line << "The first Newton correction increased |R| (|R|/ref from "
         << d.last_history[0].residual_norm / std::max(d.last_history[0].reference_force, 1e-300)
         << " to "
         << d.last_history[1].residual_norm / std::max(d.last_history[1].reference_force, 1e-300)
         << ") and the line search is off: turn it on (fem-run: solver.line_search, femdem: "
            "newton.line_search: true), which halves such corrections.";
    advice.push_back(line.str());
  }
  if (any_note_contains(d, "det F"))
    advice.push_back(
        "Elements invert (det F <= 0): smaller load increments, a finer mesh where it happens.");
  if (any_attempt(d, AttemptFailure::cycling))
    advice.push_back(
        "Newton cycled (no decrease of |R| for stall_iterations iterations): the material's "
        "response is noisier than the tolerance asks. Loosen residual_tolerance to above the "
        "noise, or make the response smoother (the DEM REV: tighter law.relaxation tolerances, "
        "a lower law.inertial_number, more grains).");
  if (any_note_contains(d, "return did not converge"))
    advice.push_back(
        "The plasticity return mapping failed at the Gauss points listed: more increments (a "
        "smaller strain step per point); on a distorted mesh, better shaped elements there.");
  if (any_attempt(d, AttemptFailure::material_failure) ||
      (any_attempt(d, AttemptFailure::line_search_failed) && !d.points.empty()))
    advice.push_back(
        "A material could not respond (the attempts' messages, the Gauss points listed): smaller "
        "load increments (more increments in the stage; femdem: loading.increments) keep each "
        "trial F closer to the converged one.");
  // Every attempt stalled within a factor 100 of the tolerance: a round-off floor (an
  // ill-conditioned system: nearly incompressible, badly shaped elements), not a divergence.
  bool near_tolerance = !d.attempts.empty() && d.residual_tolerance > 0;
  double floor = 0.0;
  for (const FailedAttempt& a : d.attempts) {
    near_tolerance = near_tolerance && a.reason == AttemptFailure::max_iterations &&
                     a.residual_ratio < 100 * d.residual_tolerance;
    floor = std::max(floor, a.residual_ratio);
  }
  if (near_tolerance) {
    std::ostringstream line;
    line << "The residual stalls just above the tolerance (|R|/ref down to " << floor
         << ", residual_tolerance " << d.residual_tolerance
         << "): Newton cannot reduce it further, typical of an ill-conditioned or locking system "
            "(a nearly incompressible material on fully integrated elements, distorted "
            "elements). A looser residual_tolerance (fem-run: solver., femdem: newton.) gets "
            "further only if this floor does not rise with the load; if it does, use a less "
            "incompressible material (Poisson ratio <= 0.45) or better shaped elements.";
    advice.push_back(line.str());
  }
  if (any_attempt(d, AttemptFailure::max_iterations) && !near_tolerance) {
    const auto& h = d.last_history;
    const bool still_decreasing = h.size() >= 2 && h.back().residual_norm < h.front().residual_norm;
    advice.push_back(
        still_decreasing
            ? "Newton reached max_iterations while the residual was still going down: raise "
              "max_iterations (newton.max_iterations) or loosen residual_tolerance if the "
              "material's response is noisy."
            : "Newton stalled at max_iterations: the tangent does not fit the response; use a "
              "consistent tangent (strategy full rather than modified or initial; for the REV, "
              "the condensed tangent, which is softer than the affine elastic one) or smaller "
              "increments.");
  }
  if (any_attempt(d, AttemptFailure::residual_growing) ||
      any_attempt(d, AttemptFailure::non_finite))
    advice.push_back(
        "The iterations diverged: smaller load increments, the line search on (newton.line_search)"
        ", a softer tangent (for the REV: law.tangent condensed rather than elastic).");
  if (any_attempt(d, AttemptFailure::line_search_failed) && d.points.empty())
    advice.push_back(
        "No trial of the Newton update could be evaluated: more line-search halvings "
        "(line_search_max) or smaller increments.");
  if (any_attempt(d, AttemptFailure::factorization_failed))
    advice.push_back(
        "The tangent is singular: check that the boundary conditions hold every rigid motion; a "
        "material that lost its stiffness (softening to zero) needs smaller increments, or the "
        "strategy full, which refactorizes at every iteration.");
  advice.push_back("A checkpoint taken now restarts from the last converged state (t = " + [&] {
    std::ostringstream t;
    t << d.converged_time;
    return t.str();
  }() + "); change the settings above in the scene before resuming.");
  return advice;
}

std::string format_diagnosis(const DivergenceDiagnosis& d) {
  std::ostringstream o;
  o << "Newton divergence in stage '" << d.stage << "'\n";
  o << "  The increment after t = " << d.converged_time << " (stage time " << d.stage_time << ", "
    << d.converged_increments << " converged increments) could not be completed: the step was"
    << " cut by cut_factor = " << d.cut_factor << " down to "
    << (d.attempts.empty() ? 0.0 : d.attempts.back().dt) << "; the next, " << d.next_dt
    << ", is below the minimum " << d.min_dt << " (min_step_fraction x nominal dt " << d.nominal_dt
    << ").\n";
  if (d.path_controlled)
    o << "  The increment was path-controlled (Stage::path_following): each dt above is a control"
         " increment, not a step of t.\n";
  o << "  The solver's state is the last converged one (t = " << d.converged_time << ").\n";

  o << "\nAttempts of this increment:\n";
  for (std::size_t k = 0; k < d.attempts.size(); ++k) {
    const FailedAttempt& a = d.attempts[k];
    o << "  " << k + 1 << ". dt = " << a.dt << ": " << to_string(a.reason) << " after "
      << a.iterations << " iteration" << (a.iterations == 1 ? "" : "s");
    if (std::isfinite(a.residual_ratio)) o << ", |R|/ref = " << a.residual_ratio;
    if (a.flagged_points > 0) o << ", " << a.flagged_points << " Gauss points flagged";
    if (!a.message.empty()) o << "\n     " << a.message;
    o << "\n";
  }
  if (d.attempts.empty()) o << "  (none recorded: the increment was started before a restart)\n";

  if (!d.last_history.empty()) {
    o << "\nNewton iterations of the last attempt:\n";
    for (const IterationReport& ir : d.last_history)
      o << "  it " << ir.iteration << "  |R| = " << ir.residual_norm
        << "  |R|/ref = " << ir.residual_norm / std::max(ir.reference_force, 1e-300)
        << "  |du.R| = " << ir.energy_norm << "  step = " << ir.step << "\n";
  }

  if (!d.largest_residuals.empty()) {
    o << "\nLargest residuals of the last attempt (free DOFs):\n";
    for (const ResidualNode& r : d.largest_residuals)
      o << "  node " << r.node_id << " at " << vec(r.position) << ": R = " << vec(r.residual)
        << ", |R| = " << r.residual.norm() << "\n";
  }

  if (!d.points.empty()) {
    constexpr std::size_t shown = 20;
    o << "\nGauss points flagged by their material in the last attempt (" << d.points.size()
      << "):\n";
    for (std::size_t k = 0; k < std::min(shown, d.points.size()); ++k) {
      const FlaggedPoint& p = d.points[k];
      o << "  element " << p.element_id << " point " << p.point << " at " << vec(p.position)
        << " ('" << p.material << "'): " << p.note << "\n";
    }
    if (d.points.size() > shown) o << "  ... and " << d.points.size() - shown << " more\n";
  }

  const std::vector<std::string> advice = divergence_advice(d);
  o << "\nWhat to change:\n";
  for (const std::string& line : advice) o << "  - " << line << "\n";
  return o.str();
}

}  // namespace femdem::fem
