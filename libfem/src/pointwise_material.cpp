#include <algorithm>
#include <optional>

#include "femdem/fem/material.hpp"

namespace femdem::fem {

void MaterialModel::output(std::string_view field, std::span<double> values) const {
  throw Error("material '" + name() + "' has no output field '" + std::string(field) + "'");
}

double PointwiseLaw::output(std::string_view field, std::span<const double> state) const {
  throw Error("law '" + name() + "' has no output field '" + std::string(field) + "'");
}

PointwiseMaterial::PointwiseMaterial(std::shared_ptr<const PointwiseLaw> law)
    : law_(std::move(law)) {
  if (!law_) throw Error("PointwiseMaterial: null law");
}

void PointwiseMaterial::initialize(std::size_t n_points) {
  n_points_ = n_points;
  const std::size_t m = law_->state_size();
  converged_.assign(n_points * m, 0.0);
  for (std::size_t q = 0; q < n_points; ++q)
    law_->initial_state(std::span<double>(converged_.data() + q * m, m));
  trial_ = converged_;
}

void PointwiseMaterial::evaluate(std::span<const Mat2> F, std::span<Mat2> P, std::span<Mat4> A,
                                 TangentRequest tangent) {
  if (F.size() != n_points_ || P.size() != n_points_)
    throw Error("material '" + name() + "': evaluate with " + std::to_string(F.size()) +
                " points, initialized with " + std::to_string(n_points_));
  const bool want_tangent = tangent == TangentRequest::consistent;
  if (want_tangent && A.size() != n_points_)
    throw Error("material '" + name() + "': tangent requested without room for it");
  const std::size_t m = law_->state_size();
  notes_.clear();
  // A failing point does not stop the loop: the others are still evaluated so that the notes
  // name every point that failed; the first failure is then rethrown as before.
  std::optional<EvaluationFailure> first_failure;
  for (std::size_t q = 0; q < n_points_; ++q) {
    try {
      law_->evaluate(F[q], std::span<const double>(converged_.data() + q * m, m), P[q],
                     want_tangent ? &A[q] : nullptr, std::span<double>(trial_.data() + q * m, m));
      if (!P[q].allFinite()) notes_.push_back({q, "non-finite stress"});
    } catch (const EvaluationFailure& failure) {
      notes_.push_back({q, failure.what()});
      if (!first_failure) first_failure = failure;
    }
  }
  if (first_failure) throw *first_failure;
}

void PointwiseMaterial::commit() {
  converged_ = trial_;
}

void PointwiseMaterial::load_state(std::span<const double> data) {
  if (data.size() != converged_.size())
    throw Error("material '" + name() + "': state of size " + std::to_string(data.size()) +
                ", expected " + std::to_string(converged_.size()));
  converged_.assign(data.begin(), data.end());
  trial_ = converged_;
}

void PointwiseMaterial::output(std::string_view field, std::span<double> values) const {
  const std::size_t m = law_->state_size();
  for (std::size_t q = 0; q < n_points_; ++q)
    values[q] = law_->output(field, std::span<const double>(converged_.data() + q * m, m));
}

}  // namespace femdem::fem
