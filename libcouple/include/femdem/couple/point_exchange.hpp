#pragma once
// Where the Gauss points of a RevMaterial are evaluated.
//
// RevMaterial evaluates the points this process owns (with its thread pool) and hands the
// results to a PointExchange, which makes every point's result known here: nothing to do when
// all points are local (the default), an all-gather across MPI ranks, or a request/response
// exchange of HDF5 files with REV tools run elsewhere (file-based co-simulation). Each point's
// result depends only on its converged state and its trial F, so the numbers never depend on
// where a point was evaluated.
//
// Call order, per Newton iteration: owned() -> (local evaluation) -> share(); per converged
// increment: committed(). save_state() of the material calls gather_states().
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "femdem/dem/rev_state.hpp"
#include "femdem/fem/types.hpp"

namespace femdem::couple {

/// The response of one Gauss point to a trial F: FEM frame, physical stress units.
struct PointResult {
  fem::Mat2 P = fem::Mat2::Zero();      ///< first Piola-Kirchhoff stress
  fem::Mat2 sigma = fem::Mat2::Zero();  ///< Cauchy stress
  fem::Mat4 A = fem::Mat4::Zero();      ///< dP/dF (when a tangent was asked)
  double cemented_fraction = 0.0, coordination = 0.0;
  /// Work done on the REV cell since its reference state, per unit reference REV area
  /// (physical stress units): the micro side of the Hill-Mandel balance.
  double work_density = 0.0;
  std::uint64_t relax_steps = 0;  ///< DEM steps of the relaxation
  std::uint64_t dem_steps = 0;    ///< all DEM steps of this evaluation (the point's cost)
  /// Seconds this evaluation spent in the DEM (drive, relaxation, probes) and in the tangent
  /// (elastic / condensed), on the thread that ran it. For the run's timing split only: not
  /// carried by the exchange records (a point evaluated elsewhere arrives with zeros).
  double dem_seconds = 0.0, tangent_seconds = 0.0;
  std::string failure;  ///< empty when the point responded
};

/// Fixed-size numeric record of a PointResult (P, sigma, A, the scalars, a failure flag), for
/// transports that move numbers only (MPI, HDF5). The failure text becomes a generic one.
inline constexpr std::size_t kPointRecordSize = 4 + 4 + 16 + 6;
void pack_point_result(const PointResult& result, std::span<double> record);
PointResult unpack_point_result(std::span<const double> record);

class PointExchange {
 public:
  virtual ~PointExchange() = default;
  /// Points (of n) that this process evaluates, in increasing order.
  virtual std::vector<std::size_t> owned(std::size_t n) const = 0;
  /// After the owned points of `results` are filled: fill the others. F_trial and `tangent` are
  /// those of the evaluation (a remote evaluator needs them).
  virtual void share(std::span<const fem::Mat2> F_trial, bool tangent,
                     std::span<PointResult> results) = 0;
  /// The last shared evaluation became the converged state (`converged` holds the committed
  /// states of the points owned here). An exchange may move states between processes here
  /// (rebalancing), after which owned() changes.
  virtual void committed(std::vector<dem::RevState>& converged) = 0;
  /// Fill the converged states of the points not owned here (checkpoints need all of them).
  virtual void gather_states(std::vector<dem::RevState>& converged) = 0;
  /// The material's converged states were replaced (a restart from a checkpoint): `converged`
  /// holds every point's state. Exchanges that keep states elsewhere take them from here.
  virtual void restored(const std::vector<dem::RevState>& converged) {}
};

/// Every point evaluated in this process.
class LocalExchange final : public PointExchange {
 public:
  std::vector<std::size_t> owned(std::size_t n) const override;
  void share(std::span<const fem::Mat2>, bool, std::span<PointResult>) override {}
  void committed(std::vector<dem::RevState>&) override {}
  void gather_states(std::vector<dem::RevState>&) override {}
};

}  // namespace femdem::couple
