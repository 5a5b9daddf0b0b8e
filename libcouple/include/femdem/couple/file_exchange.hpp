#pragma once
// File-based co-simulation (docs/cosim.md): the FEM process evaluates no Gauss point itself. For
// every evaluation of a RevMaterial it writes a request file (the trial F of every point, the
// converged base, the law), runs a launch command (make -j, a shell loop, a scheduler that
// waits) or waits for someone else to, and gathers the response files written by the REV tool
// `femdem-rev --request FILE --part i/k`, one per part. REV states travel in the response files:
// the converged state of a point is its trial state in the response to the last committed
// request (the base), so a REV tool needs nothing but the files. With REV servers
// (`femdem-rev --serve`, started once by RevServers) the states stay in the servers' memory
// instead and travel only when gathered (checkpoints): the fast mode on one machine.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "femdem/couple/point_exchange.hpp"
#include "femdem/couple/rev_material.hpp"

namespace femdem::couple {

inline constexpr int kExchangeFormatVersion = 1;

class RevServers;

struct FileExchangeOptions {
  std::filesystem::path directory;  ///< exchange folder (one subfolder per material)
  int parts = 1;                    ///< REV tool invocations per evaluation
  /// Shell command run after each request is written; {request} (the request file), {parts},
  /// {exchange} (the folder) and {material} are substituted. Empty: only wait for the parts.
  std::string launch;
  double wait_seconds = 86400.0;  ///< how long to wait for the responses after the launch
  /// Long-lived REV tools (`femdem run --servers`): started by the first request, they keep the
  /// REV states in memory; requests then split the points into fixed equal parts and responses
  /// carry no states. Null: one `femdem-rev --request` per part and request (`launch`).
  std::shared_ptr<RevServers> servers;
};

/// The REV servers of a run (docs/cosim.md, "REV servers"): a shell command, started once in
/// the background with {exchange} and {parts} substituted, that runs `femdem-rev --serve
/// {exchange} --part i/{parts}` for every part (on this machine or others that see the folder)
/// and returns when they have. Destroying it writes EXCHANGE/stop, which ends the servers, and
/// waits for the command.
class RevServers {
 public:
  RevServers(std::string command, std::filesystem::path directory, int parts);
  ~RevServers();
  RevServers(const RevServers&) = delete;
  RevServers& operator=(const RevServers&) = delete;
  /// Starts the command the first time (after the exchange folders exist: the FileExchanges
  /// clear theirs when they are made).
  void ensure_started();
  bool started() const { return pid_ > 0; }
  /// The token written to EXCHANGE/session at the start and into every request and gather.
  const std::string& session() const { return session_; }
  /// Throws if the command has ended (a server that failed, or a wrong command): the run would
  /// otherwise wait for answers that never come.
  void check_running();

 private:
  std::string command_, session_;
  std::filesystem::path directory_;
  int pid_ = -1;
  bool ended_ = false;
  int status_ = 0;
};

/// `femdem-rev --serve DIRECTORY --part I/K`: answers, for part I of every material folder of
/// DIRECTORY, the requests written for servers (request-N.h5, in order) and the gathers of the
/// converged states (gather-G.h5, answered with states-G-part-I-of-K.h5), keeping its points'
/// converged and last trial REV states in memory, for the session named in DIRECTORY/session.
/// Returns when DIRECTORY/stop appears, when DIRECTORY/session names another session (a later
/// run in the same folder), or after `idle_exit_s` seconds without a file to answer; an error is
/// written to DIRECTORY/error-part-I-of-K.txt (the FEM process reports it) and rethrown.
struct ServeReport {
  long long requests = 0, gathers = 0;
  long long moves = 0;  ///< requests with a new split whose states this server read from files
  std::uint64_t dem_steps = 0;  ///< of the points driven (not those answered again)
  /// Points asked again at the F of the server's last answer, from the same converged states
  /// (law.reuse), answered without a DEM run.
  std::uint64_t reused = 0;
  double read_s = 0, evaluate_s = 0, write_s = 0;
};
ServeReport serve_requests(const std::filesystem::path& directory, int part, int parts, int threads,
                           double idle_exit_s);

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
  /// With REV servers: how many commits moved points between the servers (balance by cost).
  int rebalances() const { return rebalances_; }

 private:
  std::filesystem::path folder() const { return options_.directory / material_; }
  FileExchangeOptions options_;
  std::string material_;
  RevLawOptions law_;
  long long next_request_ = 0, last_request_ = -1, base_ = -1, next_gather_ = 0;
  /// With servers: the states of the last gather and the request they belong to.
  long long gathered_base_ = -2;
  std::vector<dem::RevState> gathered_;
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
  /// REV servers: the points' split (equal counts at first; at a commit, balanced by the DEM
  /// steps of the last request when that shortens the slowest part by more than
  /// kServerRebalanceGain), the last request's cost per point, and a pending move: the gather
  /// (and its split) whose states files the servers whose points change read with the next
  /// request.
  std::vector<std::size_t> server_offsets_, moving_offsets_;
  std::vector<double> last_cost_;
  long long moving_gather_ = -1;
  int rebalances_ = 0;
  const std::vector<std::size_t>& server_offsets(std::size_t n);
  void rebalance_servers();
  /// Writes gather-G.h5 for the states of the base in the servers' current split and waits for
  /// their states files; returns G (the files stay in the folder).
  long long request_gather(const std::vector<std::size_t>& offsets);
  /// Waits for `path`, checking that the servers (if any) still run and have reported no error
  /// for `part`.
  void wait_for(const std::filesystem::path& path, int part,
                std::chrono::steady_clock::time_point deadline);
};

/// The DEM steps an evaluation of a point will take, known before it runs: the drive
/// (ceil(|F_trial - F_n|_2 / I / dt), as plan_drive) plus its relaxation cap, times 5 with the
/// perturbation tangent (four probes), plus the condensed tangent's sparse LU counted as
/// kCondensedStepsPerGrain DEM steps per grain (measured: 7 ms ~ 350 steps of a 400-grain REV,
/// docs/benchmarks.md). What the file exchange balances the parts by.
inline constexpr double kCondensedStepsPerGrain = 0.9;
/// REV servers move points between them at a commit when the balanced split's slowest part is
/// more than this fraction faster than the current split's (a move costs a gather: every server
/// writes its states, the servers whose points change read them, ~0.3 s at the paper's size).
inline constexpr double kServerRebalanceGain = 0.05;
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
  // Wall seconds of the three phases: reading the request and the converged states, evaluating
  // the points, packing and writing the response (docs/benchmarks.md, "cost of the files").
  double read_s = 0, evaluate_s = 0, write_s = 0;
};
PartReport evaluate_request_part(const std::filesystem::path& request, int part, int parts,
                                 int threads);

/// Name of the response file of part `part` of `parts` to request number `request`.
std::string response_name(long long request, int part, int parts);
std::string request_name(long long request);
/// `text` with every `key` replaced by `value` (the {request}, {parts}, ... of the commands).
std::string substitute(std::string text, const std::string& key, const std::string& value);

}  // namespace femdem::couple
