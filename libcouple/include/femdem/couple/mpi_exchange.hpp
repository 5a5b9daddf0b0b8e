#pragma once
// Gauss points spread over MPI ranks (docs/cosim.md). Every rank runs the same (small) FEM
// problem; each evaluates the REVs of the points it owns, and an all-gather gives every rank
// every result, so all ranks take identical Newton steps. Ownership is a set of contiguous
// ranges of about equal measured cost (DEM steps of the last evaluation), recomputed at every
// commit; REV states whose owner changes are sent to the new owner. Costs are step counts, not
// clock times, so the assignment and the numbers never depend on timing, and a point's result
// never depends on its rank: the same numbers for any rank count.
//
// Built only when CMake finds MPI (target femdem::couple_mpi).
#include <mpi.h>

#include "femdem/couple/point_exchange.hpp"

namespace femdem::couple {

class MpiExchange final : public PointExchange {
 public:
  explicit MpiExchange(MPI_Comm comm = MPI_COMM_WORLD);
  std::vector<std::size_t> owned(std::size_t n) const override;
  void share(std::span<const fem::Mat2> F_trial, bool tangent,
             std::span<PointResult> results) override;
  void committed(std::vector<dem::RevState>& converged) override;
  void gather_states(std::vector<dem::RevState>& converged) override;
  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Current ownership: rank r owns [ranges()[r], ranges()[r+1]).
  const std::vector<std::size_t>& ranges() const { return ranges_; }
  /// States moved between ranks at the last commit.
  std::size_t last_migrations() const { return last_migrations_; }

 private:
  void ensure_ranges(std::size_t n) const;
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  mutable std::vector<std::size_t> ranges_;
  std::vector<double> cost_;
  std::size_t last_migrations_ = 0;
};

}  // namespace femdem::couple
