#pragma once
// The constitutive seam. The solver talks only to MaterialModel, a batched interface that the
// coupling library implements with one DEM REV per Gauss point; simple laws are written as
// PointwiseLaw and wrapped by PointwiseMaterial.
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "femdem/fem/types.hpp"

namespace femdem::fem {

/// What the solver needs from an evaluation besides the stress.
enum class TangentRequest {
  none,       ///< stress only (modified / initial Newton iterations, line search trials)
  consistent  ///< the consistent tangent A = dP/dF of the trial response
};

/// A point of a MaterialModel that misbehaved in the last evaluate(), and how (for the
/// solver's divergence diagnosis). `point` is the index within the model (the block order the
/// solver evaluates in).
struct PointNote {
  std::size_t point = 0;
  std::string note;
};

/// A batch of material points. All trial evaluations start from the converged states, so a
/// rejected Newton iteration or increment is simply followed by another evaluate().
class MaterialModel {
 public:
  virtual ~MaterialModel() = default;
  virtual std::string name() const = 0;
  /// Allocates n_points points in their initial (reference, stress-free or preset) state.
  virtual void initialize(std::size_t n_points) = 0;
  virtual std::size_t size() const = 0;
  /// Trial response at F_trial[q] from the converged state of each point q; converged states
  /// are left untouched. A is written only when tangent == consistent (it may be empty then).
  /// Throws EvaluationFailure when a point cannot respond (the solver then cuts the step).
  virtual void evaluate(std::span<const Mat2> F_trial, std::span<Mat2> P, std::span<Mat4> A,
                        TangentRequest tangent) = 0;
  /// Makes the states of the last evaluate() the converged states.
  virtual void commit() = 0;
  /// Converged states, serialized (checkpoints, file-based co-simulation).
  virtual std::vector<double> save_state() const = 0;
  virtual void load_state(std::span<const double> data) = 0;
  /// Names of per-point scalar output fields (e.g. "equivalent_plastic_strain").
  virtual std::vector<std::string> output_names() const { return {}; }
  /// Values of one output field for every point, from the converged states.
  virtual void output(std::string_view field, std::span<double> values) const;
  /// Notes of the last evaluate() (also one that threw) for the points that misbehaved: a
  /// failure, an unsettled internal iteration, ... Only read when the solver gives up, so it may
  /// be computed on demand; empty by default.
  virtual std::vector<PointNote> trial_notes() const { return {}; }
};

/// A law evaluated one point at a time with an explicit, copyable state (a fixed number of
/// doubles): (F, state_in) -> (P, A optional, state_out).
class PointwiseLaw {
 public:
  virtual ~PointwiseLaw() = default;
  virtual std::string name() const = 0;
  virtual std::size_t state_size() const { return 0; }
  /// State of a virgin point (size state_size()).
  virtual void initial_state(std::span<double> state) const {}
  /// A may be null (no tangent wanted). state_in and state_out never alias.
  virtual void evaluate(const Mat2& F, std::span<const double> state_in, Mat2& P, Mat4* A,
                        std::span<double> state_out) const = 0;
  virtual std::vector<std::string> output_names() const { return {}; }
  virtual double output(std::string_view field, std::span<const double> state) const;
};

/// Adapts a PointwiseLaw to the batched MaterialModel; keeps converged and trial states.
class PointwiseMaterial final : public MaterialModel {
 public:
  explicit PointwiseMaterial(std::shared_ptr<const PointwiseLaw> law);
  std::string name() const override { return law_->name(); }
  void initialize(std::size_t n_points) override;
  std::size_t size() const override { return n_points_; }
  void evaluate(std::span<const Mat2> F_trial, std::span<Mat2> P, std::span<Mat4> A,
                TangentRequest tangent) override;
  void commit() override;
  std::vector<double> save_state() const override { return converged_; }
  void load_state(std::span<const double> data) override;
  std::vector<std::string> output_names() const override { return law_->output_names(); }
  void output(std::string_view field, std::span<double> values) const override;
  const PointwiseLaw& law() const { return *law_; }
  /// The points of the last evaluate() whose law threw EvaluationFailure (its message) or
  /// returned a non-finite stress.
  std::vector<PointNote> trial_notes() const override { return notes_; }

 private:
  std::shared_ptr<const PointwiseLaw> law_;
  std::size_t n_points_ = 0;
  std::vector<double> converged_, trial_;
  std::vector<PointNote> notes_;
};

}  // namespace femdem::fem
