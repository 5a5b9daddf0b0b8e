#pragma once
// Anderson acceleration of the Newton corrections within one increment attempt.
//
// Why: with a tangent that is not the consistent one (the DEM REV's elastic tangent, the
// modified and initial strategies) Newton converges linearly, and every iteration costs a full
// evaluation of the materials (for FEM x DEM: every REV driven again), while the linear algebra
// is nearly free. Anderson's method (Walker & Ni 2011, type II) combines the last `depth`
// corrections into a better one at no extra material evaluation: with x_k the free unknowns and
// f_k = -K^{-1} R(x_k) the plain correction, it takes the combination gamma that minimizes
// |f_k - dF gamma| over the differences dF of the recent f and returns
//   f_k - (dX + dF) gamma,
// with dX the differences of the recent x. For a linear residual with a fixed K this is GMRES
// on the preconditioned system (in exact arithmetic).
#include <deque>

#include <Eigen/Dense>

namespace femdem::fem {

class AndersonAccelerator {
 public:
  explicit AndersonAccelerator(int depth) : depth_(depth) {}

  /// Forget the history: the next correct() returns the plain correction.
  void reset() {
    x_differences_.clear();
    f_differences_.clear();
    have_previous_ = false;
  }

  /// x: the free unknowns now; correction: the plain Newton correction there. Returns the
  /// accelerated correction (the plain one at the first call after a reset).
  Eigen::VectorXd correct(const Eigen::VectorXd& x, const Eigen::VectorXd& correction) {
    combined_ = false;
    if (depth_ <= 0) return correction;
    if (have_previous_) {
      x_differences_.push_back(x - previous_x_);
      f_differences_.push_back(correction - previous_correction_);
      if (static_cast<int>(x_differences_.size()) > depth_) {
        x_differences_.pop_front();
        f_differences_.pop_front();
      }
    }
    previous_x_ = x;
    previous_correction_ = correction;
    have_previous_ = true;
    const auto columns = static_cast<Eigen::Index>(f_differences_.size());
    if (columns == 0) return correction;
    Eigen::MatrixXd dF(correction.size(), columns), dX(correction.size(), columns);
    for (Eigen::Index c = 0; c < columns; ++c) {
      dF.col(c) = f_differences_[c];
      dX.col(c) = x_differences_[c];
    }
    // Column-pivoting QR with a relative threshold: nearly parallel differences (a stalled or
    // noisy iteration) drop out of the combination instead of blowing gamma up.
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(dF);
    qr.setThreshold(1e-10);
    const Eigen::VectorXd gamma = qr.solve(correction);
    if (!gamma.allFinite()) {
      reset();
      return correction;
    }
    combined_ = true;
    return correction - (dX + dF) * gamma;
  }

  int depth() const { return depth_; }
  /// Whether the last correct() changed the correction (false: the plain one was returned).
  bool combined() const { return combined_; }

 private:
  int depth_ = 0;
  bool have_previous_ = false, combined_ = false;
  Eigen::VectorXd previous_x_, previous_correction_;
  std::deque<Eigen::VectorXd> x_differences_, f_differences_;
};

}  // namespace femdem::fem
