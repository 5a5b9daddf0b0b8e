#pragma once
// File-based co-simulation (docs/cosim.md): the FEM process evaluates no Gauss point itself. For
// every evaluation of a RevMaterial it writes a request file (the trial F of every point, the
// converged base, the law), runs a launch command (make -j, a shell loop, a scheduler that
// waits) or waits for someone else to, and gathers the response files written by the REV tool
// `femdem-rev --request FILE --part i/k`, one per part. REV states travel in the response files:
// the converged state of a point is its trial state in the response to the last committed
// request (the base), so a REV tool needs nothing but the files.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "femdem/couple/point_exchange.hpp"
#include "femdem/couple/rev_material.hpp"

namespace femdem::couple {

inline constexpr int kExchangeFormatVersion = 1;

struct FileExchangeOptions {
  std::filesystem::path directory;  ///< exchange folder (one subfolder per material)
  int parts = 1;                    ///< REV tool invocations per evaluation
  /// Shell command run after each request is written; {request} (the request file), {parts},
  /// {exchange} (the folder) and {material} are substituted. Empty: only wait for the parts.
  std::string launch;
  double wait_seconds = 86400.0;  ///< how long to wait for the responses after the launch
};

class FileExchange final : public PointExchange {
 public:
  /// `material`: a folder name (e.g. the physical group). `initial_states`: the REVs before the
  /// first commit, point q starting from initial_states[q % k] as in RevMaterial (written once
  /// to MATERIAL/initial-K.h5). Clears MATERIAL/ first.
  FileExchange(FileExchangeOptions options, std::string material,
               const std::vector<dem::RevState>& initial_states, const RevLawOptions& law);
  std::vector<std::size_t> owned(std::size_t) const override { return {}; }
  void share(std::span<const fem::Mat2> F_trial, bool tangent,
             std::span<PointResult> results) override;
  void committed(std::vector<dem::RevState>& converged) override;
  void gather_states(std::vector<dem::RevState>& converged) override;
  /// A restart: every point's state becomes its own initial file (initial-q.h5), the base none.
  void restored(const std::vector<dem::RevState>& converged) override;
  /// Requests written so far.
  long long requests() const { return next_request_; }

 private:
  std::filesystem::path folder() const { return options_.directory / material_; }
  FileExchangeOptions options_;
  std::string material_;
  RevLawOptions law_;
  long long next_request_ = 0, last_request_ = -1, base_ = -1;
  std::size_t initial_states_ = 1;
  /// For the split of a request into parts (planned_cost): each point's converged F (FEM
  /// frame), the F of the last request (converged at its commit), and its REV's time step and
  /// grain count.
  std::vector<fem::Mat2> converged_F_, last_F_;
  std::vector<double> time_step_, grains_;
  std::vector<double> planned_costs(std::span<const fem::Mat2> F_trial, bool tangent);
  /// Sets converged_F_, time_step_ and grains_ from the states points start from (initial or
  /// restored).
  void plan_from(const std::vector<dem::RevState>& states);
};

/// The DEM steps an evaluation of a point will take, known before it runs: the drive
/// (ceil(|F_trial - F_n|_2 / I / dt), as plan_drive) plus its relaxation cap, times 5 with the
/// perturbation tangent (four probes), plus the condensed tangent's sparse LU counted as
/// kCondensedStepsPerGrain DEM steps per grain (measured: 7 ms ~ 350 steps of a 400-grain REV,
/// docs/benchmarks.md). What the file exchange balances the parts by.
inline constexpr double kCondensedStepsPerGrain = 0.9;
double planned_point_cost(const fem::Mat2& F_converged, const fem::Mat2& F_trial, double time_step,
                          double grains, bool tangent, const RevLawOptions& law);

/// Split n points into `parts` contiguous ranges of about equal total cost (all costs equal
/// when `cost` is empty). Deterministic; returns parts + 1 offsets.
std::vector<std::size_t> balanced_ranges(std::size_t n, int parts, const std::vector<double>& cost);

/// The REV tool's work: evaluate part `part` (0-based) of `parts` of a request file, write its
/// response file (atomically) next to it.
struct PartReport {
  std::filesystem::path response;
  std::size_t first = 0, count = 0;
  std::uint64_t dem_steps = 0;
  int failures = 0;
};
PartReport evaluate_request_part(const std::filesystem::path& request, int part, int parts,
                                 int threads);

/// Name of the response file of part `part` of `parts` to request number `request`.
std::string response_name(long long request, int part, int parts);
std::string request_name(long long request);

}  // namespace femdem::couple
