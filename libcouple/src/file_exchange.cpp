// The file-based co-simulation protocol, both ends (docs/cosim.md): the FEM side (FileExchange),
// the one-shot REV tool's part of a request (evaluate_request_part) and the REV servers' loop
// (serve_requests), which share the request reader, the states' decoding and the response
// writer below.
#include "femdem/couple/file_exchange.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>

#include <Eigen/SVD>

#include "femdem/couple/thread_pool.hpp"
#include "femdem/fem/results.hpp"
#include "femdem/dem/rev_io.hpp"
#include "h5_file.hpp"

namespace femdem::couple {

namespace {
const char* kRequestFormat = "femdem-exchange-request";
const char* kResponseFormat = "femdem-exchange-response";
const char* kGatherFormat = "femdem-exchange-gather";
const char* kStatesFormat = "femdem-exchange-states";

std::chrono::steady_clock::time_point wait_deadline(double seconds) {
  return std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(
             std::chrono::duration<double>(seconds));
}

// How long to sleep between two looks for a file after waiting `waited` for it: 1/200 of the
// wait, within 1 .. 10 ms. An answer is then seen at most 0.5 % (or 1 ms) late, and a process
// waiting through a long evaluation looks 100 times a second, not 1000: on a machine whose
// cores all run the REVs, a waiting process that polls every millisecond takes time from them.
constexpr auto kServerCheckPeriod = std::chrono::milliseconds(100);

std::chrono::steady_clock::duration poll_interval(std::chrono::steady_clock::duration waited) {
  return std::clamp<std::chrono::steady_clock::duration>(waited / 200, std::chrono::milliseconds(1),
                                                         std::chrono::milliseconds(10));
}

std::string gather_name(long long gather) {
  return "gather-" + std::to_string(gather) + ".h5";
}
std::string states_name(long long gather, int part, int parts) {
  return "states-" + std::to_string(gather) + "-part-" + std::to_string(part) + "-of-" +
         std::to_string(parts) + ".h5";
}

std::vector<double> flat(const fem::Mat2& m) {
  return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
}

// The law travels in the request, so that a REV tool needs no scene file.
void write_law(h5::Writer& w, const RevLawOptions& law) {
  w.attribute("sigma2", law.sigma2);
  w.attribute("inertial_number", law.inertial_number);
  w.attribute("unbalanced_tolerance", law.unbalanced_tolerance);
  w.attribute("kinetic_tolerance", law.kinetic_tolerance);
  w.attribute("max_relax_steps", static_cast<double>(law.max_relax_steps));
  w.attribute("relax_per_deform_step", law.relax_per_deform_step);
  w.attribute("tangent_kind", static_cast<double>(static_cast<int>(law.tangent)));
  w.attribute("perturbation", law.perturbation);
  w.attribute("max_increment", law.max_increment);
  w.attribute("loading_time_step", law.loading_time_step);
  w.attribute("rev_solver", static_cast<double>(static_cast<int>(law.solver)));
  w.attribute("static_tolerance", law.static_tolerance);
  w.doubles("frame", flat(law.frame), 4, 0);
}

// A numeric attribute within [lo, hi] (finite), or an error naming the file and the attribute.
double bounded(const h5::Reader& r, const char* name, double lo, double hi, bool integral = false) {
  const double v = r.attribute(name);
  if (!(v >= lo && v <= hi) || (integral && v != std::floor(v))) {
    // %g: the bounds span 1e-300 .. 1e300, which std::to_string prints as 0.000000 or 300 digits.
    char text[160];
    std::snprintf(text, sizeof text, "' is '%g', expected %sin [%g, %g]", v,
                  integral ? "an integer " : "a number ", lo, hi);
    throw std::runtime_error(r.path().string() + ": attribute '" + name + text);
  }
  return v;
}

RevLawOptions read_law(const h5::Reader& r) {
  RevLawOptions law;
  law.sigma2 = bounded(r, "sigma2", 1e-300, 1e300);
  law.inertial_number = bounded(r, "inertial_number", 1e-300, 1.0);
  law.unbalanced_tolerance = bounded(r, "unbalanced_tolerance", 0.0, 1e300);
  law.kinetic_tolerance = bounded(r, "kinetic_tolerance", 0.0, 1e300);
  law.max_relax_steps = static_cast<std::uint64_t>(bounded(r, "max_relax_steps", 0.0, 1e15, true));
  law.relax_per_deform_step = bounded(r, "relax_per_deform_step", 0.0, 1e15);
  // 0 elastic, 1 perturbation, 2 condensed: the enumerators' order, as written by write_law.
  law.tangent = static_cast<TangentKind>(static_cast<int>(bounded(r, "tangent_kind", 0, 2, true)));
  law.perturbation = bounded(r, "perturbation", 1e-300, 1.0);
  law.max_increment = bounded(r, "max_increment", 1e-300, 1e300);
  // Absent in a request of an older femdem: 0, each state's own time step (what it meant then).
  if (r.has_attribute("loading_time_step"))
    law.loading_time_step = bounded(r, "loading_time_step", 0.0, 1e300);
  // Absent in a request of an older femdem: the dynamic drive (the only solver then).
  if (r.has_attribute("rev_solver")) {
    law.solver = static_cast<RevSolver>(static_cast<int>(bounded(r, "rev_solver", 0, 1, true)));
    law.static_tolerance = bounded(r, "static_tolerance", 1e-300, 1.0);
  }
  const std::vector<double> q = r.doubles("frame", 4, 0);
  law.frame << q[0], q[1], q[2], q[3];
  // F_rev = Q F Q^T must be a rotation of F: a non-finite or non-orthogonal Q would hand the REV
  // a deformation gradient the FEM never asked for.
  // (The test RevMaterial applies to a scene's frame.)
  if (!law.frame.allFinite() ||
      !(law.frame * law.frame.transpose()).isApprox(Eigen::Matrix2d::Identity(), 1e-12))
    throw std::runtime_error(r.path().string() + ": dataset 'frame' is not an orthogonal matrix");
  return law;
}

struct Request {
  long long id = 0, base = -1;
  bool tangent = false;
  std::size_t n_points = 0;
  int parts = 1;
  std::size_t initial_states = 1;
  bool servers = false;  // written for REV servers (serve_requests): the states stay in them
  std::string session;   // with servers: the run's session (EXCHANGE/session)
  std::vector<std::uint64_t> offsets;
  // With servers, after a commit that moved points between them: the gather whose states files
  // hold the base's states, and the split those files have (-1: no move).
  long long states_gather = -1;
  std::vector<std::uint64_t> states_offsets;
  RevLawOptions law;
  std::vector<double> F;  // n x 4
};

Request read_request(const std::filesystem::path& path, bool with_F) {
  const h5::Reader r(path, kRequestFormat, kExchangeFormatVersion);
  Request q;
  q.id = static_cast<long long>(bounded(r, "request", 0, 1e15, true));
  q.base = static_cast<long long>(bounded(r, "base", -1, 1e15, true));
  if (q.base >= q.id)
    throw std::runtime_error(path.string() + ": attribute 'base' must be an earlier request");
  q.tangent = bounded(r, "tangent", 0, 1, true) != 0.0;
  q.n_points = static_cast<std::size_t>(bounded(r, "n_points", 0, 1e7, true));
  q.parts = static_cast<int>(bounded(r, "parts", 1, 1e6, true));
  q.initial_states = static_cast<std::size_t>(bounded(r, "initial_states", 1, 4096, true));
  q.servers = r.attribute_or("servers", 0.0) != 0.0;
  if (q.servers) q.session = r.string_attribute("session");
  q.offsets = r.uint64s("part_offsets", static_cast<std::size_t>(q.parts) + 1);
  if (q.offsets.front() != 0 || q.offsets.back() != q.n_points ||
      !std::is_sorted(q.offsets.begin(), q.offsets.end()))
    throw std::runtime_error(path.string() + ": 'part_offsets' must increase from 0 to n_points");
  q.states_gather = static_cast<long long>(r.attribute_or("states_gather", -1.0));
  if (q.states_gather >= 0) {
    q.states_offsets = r.uint64s("states_offsets", static_cast<std::size_t>(q.parts) + 1);
    if (q.states_offsets.front() != 0 || q.states_offsets.back() != q.n_points ||
        !std::is_sorted(q.states_offsets.begin(), q.states_offsets.end()))
      throw std::runtime_error(path.string() +
                               ": 'states_offsets' must increase from 0 to n_points");
  }
  q.law = read_law(r);
  if (with_F) {
    q.F = r.doubles("F", q.n_points, 4);
    for (double v : q.F)
      if (!std::isfinite(v))
        throw std::runtime_error(path.string() + ": dataset 'F' has a non-finite value");
  }
  return q;
}

// The converged states of points [first, first + count) after request `base` of `folder`: the
// initial REVs (base < 0: point q starts from initial-(q mod k).h5, as in
// RevMaterial::initialize) or the serialized trial states in the base's responses (whatever
// split the base had). `state(k)` decodes one point, so that a part's threads each decode the
// points they evaluate: at the paper's size (508 states, 30 MB) decoding them all first took
// 0.2 s of one thread per request (docs/benchmarks.md, "cost of the files").
class BaseStates {
 public:
  BaseStates(const std::filesystem::path& folder, long long base, std::size_t first,
             std::size_t count, std::size_t initial_states)
      : first_(first), count_(count) {
    if (base < 0) {
      for (std::size_t k = 0; k < std::min(initial_states, count); ++k) {
        const std::size_t which = (first + k) % initial_states;
        initial_.push_back(
            dem::load_rev((folder / ("initial-" + std::to_string(which) + ".h5")).string()));
        initial_.back().track_energy = false;  // as RevMaterial's converged states
      }
      return;
    }
    const Request b = read_request(folder / request_name(base), false);
    std::vector<PartFile> files;
    for (int j = 0; j < b.parts; ++j)
      files.push_back({folder / response_name(base, j, b.parts), kResponseFormat, b.offsets[j],
                       b.offsets[j + 1]});
    load(files, folder.string() + ": the responses to request " + std::to_string(base));
  }

  /// The states of the parts' files (the REV servers' answers to a gather, serve_requests).
  struct PartFile {
    std::filesystem::path path;
    const char* format;
    std::size_t lo, hi;  // the points of the file
  };
  BaseStates(const std::vector<PartFile>& files, std::size_t first, std::size_t count,
             const std::string& what)
      : first_(first), count_(count) {
    load(files, what);
  }

  dem::RevState state(std::size_t k) const {
    if (!initial_.empty()) return initial_[k % initial_.size()];
    const Slice& slice = slices_[k];
    std::size_t offset = slice.begin;
    dem::RevState s = read_state(data_[slice.file], offset);
    if (offset != slice.end)
      throw std::runtime_error(files_[slice.file].string() + ": state of point " +
                               std::to_string(first_ + k) + " has the wrong length");
    s.track_energy = false;
    return s;
  }

 private:
  struct Slice {
    std::size_t file, begin, end;  // the point's doubles [begin, end) in data_[file]
  };
  void load(const std::vector<PartFile>& files, const std::string& what) {
    for (const PartFile& file : files) {
      const std::size_t lo = file.lo, hi = file.hi;
      if (hi <= first_ || lo >= first_ + count_ || hi == lo) continue;
      const h5::Reader r(file.path, file.format, kExchangeFormatVersion);
      const std::vector<std::uint64_t> offsets = r.uint64s("state_offsets", hi - lo + 1);
      if (!std::is_sorted(offsets.begin(), offsets.end()))
        throw std::runtime_error(file.path.string() + ": 'state_offsets' must not decrease");
      files_.push_back(file.path);
      data_.push_back(r.doubles("state_data", offsets.back(), 0));
      for (std::size_t q = std::max(lo, first_); q < std::min(hi, first_ + count_); ++q)
        slices_.push_back({files_.size() - 1, offsets[q - lo], offsets[q - lo + 1]});
    }
    if (slices_.size() != count_)
      throw std::runtime_error(what + " do not cover points " + std::to_string(first_) + ".." +
                               std::to_string(first_ + count_ - 1));
  }
  std::size_t first_, count_;
  std::vector<dem::RevState> initial_;
  std::vector<std::filesystem::path> files_;
  std::vector<std::vector<double>> data_;
  std::vector<Slice> slices_;
};

// Points [first, first + count) of a request evaluated on the pool from their converged states
// (`converged(k)`: point first + k's): the results and the trial states.
struct Evaluated {
  std::vector<PointResult> results;
  std::vector<dem::RevState> trials;
  std::vector<char> answered_again;  // 1: taken from `previous` (evaluate_range), no DEM run
};
// A server's last answer, from the same converged states as this request: its F, results and
// trial states. A point asked at exactly that F gets that answer again instead of a DEM run — the
// same numbers, since an evaluation is a function of the converged state and F (law.reuse sends a
// reused point at the F of its last evaluation).
struct PreviousAnswer {
  const std::vector<double>& F;
  const std::vector<PointResult>& results;
  const std::vector<dem::RevState>& trials;
};
template <class Converged>
Evaluated evaluate_range(const Request& request, std::size_t first, std::size_t count,
                         ThreadPool& pool, const Converged& converged,
                         const PreviousAnswer* previous = nullptr) {
  Evaluated e;
  e.results.resize(count);
  e.trials.resize(count);
  e.answered_again.assign(count, 0);
  pool.parallel_for(count, [&](std::size_t k) {
    const std::size_t q = first + k;
    if (previous && std::equal(request.F.begin() + 4 * q, request.F.begin() + 4 * q + 4,
                               previous->F.begin() + 4 * k)) {
      e.results[k] = previous->results[k];
      e.trials[k] = previous->trials[k];
      e.answered_again[k] = 1;
      return;
    }
    fem::Mat2 F;
    F << request.F[4 * q], request.F[4 * q + 1], request.F[4 * q + 2], request.F[4 * q + 3];
    e.results[k] = evaluate_rev_point(converged(k), F, request.tangent, request.law, &e.trials[k]);
    e.trials[k].track_energy = false;  // as a converged state read back from a file
  });
  return e;
}

// States serialized side by side into one buffer sized first (one allocation, each thread
// filling the slices of its points): the `state_offsets` and `state_data` datasets.
void write_states(h5::Writer& w, const std::vector<dem::RevState>& states, ThreadPool& pool) {
  std::vector<std::uint64_t> offsets(states.size() + 1, 0);
  for (std::size_t k = 0; k < states.size(); ++k)
    offsets[k + 1] = offsets[k] + serialized_state_size(states[k]);
  std::unique_ptr<double[]> data(new double[offsets.back()]);  // no zero fill
  pool.parallel_for(states.size(), [&](std::size_t k) {
    write_state(states[k], std::span<double>(data.get() + offsets[k], offsets[k + 1] - offsets[k]));
  });
  w.uint64s("state_offsets", offsets);
  w.doubles("state_data", std::span<const double>(data.get(), offsets.back()), offsets.back(), 0);
}

// The response of a part: the records of its points, and their trial states unless the REV
// servers keep them (`trials` null: empty state datasets).
std::uint64_t write_response(const std::filesystem::path& path, long long request, int part,
                             int parts, std::size_t first, const Evaluated& e,
                             const std::vector<dem::RevState>* trials, ThreadPool& pool,
                             int& failure_count) {
  const std::size_t count = e.results.size();
  std::vector<double> records(count * kPointRecordSize);
  std::string failures;
  std::uint64_t dem_steps = 0;
  for (std::size_t k = 0; k < count; ++k) {
    pack_point_result(e.results[k],
                      std::span<double>(records).subspan(k * kPointRecordSize, kPointRecordSize));
    dem_steps += e.results[k].dem_steps;
    if (!e.results[k].failure.empty()) {
      ++failure_count;
      if (failures.empty())
        failures = "point " + std::to_string(first + k) + ": " + e.results[k].failure;
    }
  }
  h5::Writer w(path, kResponseFormat, kExchangeFormatVersion);
  w.attribute("request", static_cast<double>(request));
  w.attribute("part", part);
  w.attribute("parts", parts);
  w.attribute("first", static_cast<double>(first));
  w.attribute("count", static_cast<double>(count));
  w.string_attribute("failures", failures);
  w.doubles("records", records, count, kPointRecordSize);
  if (trials) {
    write_states(w, *trials, pool);
  } else {
    w.uint64s("state_offsets", std::vector<std::uint64_t>(count + 1, 0));
    w.doubles("state_data", std::span<const double>(), 0, 0);
  }
  w.commit();
  return dem_steps;
}
}  // namespace

std::string substitute(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos;
       at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
  return text;
}

std::string request_name(long long request) {
  return "request-" + std::to_string(request) + ".h5";
}
std::string response_name(long long request, int part, int parts) {
  return "response-" + std::to_string(request) + "-part-" + std::to_string(part) + "-of-" +
         std::to_string(parts) + ".h5";
}

std::vector<std::size_t> balanced_ranges(std::size_t n, int parts,
                                         const std::vector<double>& cost) {
  std::vector<std::size_t> offsets(static_cast<std::size_t>(parts) + 1, n);
  offsets[0] = 0;
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t q = 0; q < n; ++q)
    prefix[q + 1] = prefix[q] + (cost.size() == n ? std::max(cost[q], 1.0) : 1.0);
  // Boundary i: the first point whose cumulative cost reaches i/parts of the total.
  std::size_t q = 0;
  for (int i = 1; i < parts; ++i) {
    const double target = prefix[n] * i / parts;
    while (q < n && prefix[q + 1] <= target) ++q;
    // Take the point whose inclusion lands closer to the target.
    std::size_t boundary = q;
    if (q < n && prefix[q + 1] - target < target - prefix[q]) boundary = q + 1;
    offsets[i] = std::max(boundary, offsets[i - 1]);
  }
  return offsets;
}

double planned_point_cost(const fem::Mat2& F_converged, const fem::Mat2& F_trial, double time_step,
                          double grains, bool tangent, const RevLawOptions& law) {
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(F_trial - F_converged);  // rotation invariant
  const DriveSteps steps = drive_steps(svd.singularValues()(0), time_step, law);
  double cost = static_cast<double>(steps.drive + steps.relax_cap);
  if (tangent && law.tangent == TangentKind::perturbation) cost *= 5.0;
  if (tangent && law.tangent == TangentKind::condensed) cost += kCondensedStepsPerGrain * grains;
  return cost;
}

std::vector<double> FileExchange::planned_costs(std::span<const fem::Mat2> F_trial, bool tangent) {
  const std::size_t n = F_trial.size();
  if (converged_F_.size() != n) {  // before the first commit: point q is initial state q % k
    const std::vector<fem::Mat2> initial_F = converged_F_;
    const std::vector<double> initial_dt = time_step_, initial_grains = grains_;
    converged_F_.resize(n);
    time_step_.resize(n);
    grains_.resize(n);
    for (std::size_t q = 0; q < n; ++q) {
      converged_F_[q] = initial_F[q % initial_F.size()];
      time_step_[q] = initial_dt[q % initial_dt.size()];
      grains_[q] = initial_grains[q % initial_grains.size()];
    }
  }
  std::vector<double> cost(n);
  for (std::size_t q = 0; q < n; ++q)
    cost[q] =
        planned_point_cost(converged_F_[q], F_trial[q], time_step_[q], grains_[q], tangent, law_);
  return cost;
}

FileExchange::FileExchange(FileExchangeOptions options, std::string material,
                           const std::vector<dem::RevState>& initial_states,
                           const RevLawOptions& law)
    : options_(std::move(options)),
      material_(std::move(material)),
      law_(law),
      initial_states_(initial_states.size()) {
  if (options_.parts < 1) throw std::invalid_argument("file exchange: parts must be >= 1");
  if (initial_states.empty()) throw std::invalid_argument("file exchange: no initial REV state");
  std::filesystem::remove_all(folder());
  std::filesystem::create_directories(folder());
  for (std::size_t k = 0; k < initial_states.size(); ++k)
    dem::save_rev((folder() / ("initial-" + std::to_string(k) + ".h5")).string(),
                  initial_states[k]);
  plan_from(initial_states);
}

void FileExchange::plan_from(const std::vector<dem::RevState>& states) {
  converged_F_.clear();
  time_step_.clear();
  grains_.clear();
  for (const dem::RevState& state : states) {
    // F in the FEM frame: F_rev = Q F Q^T.
    converged_F_.push_back(law_.frame.transpose() * dem::deformation_gradient(state) * law_.frame);
    time_step_.push_back(loading_time_step(state, law_));
    grains_.push_back(static_cast<double>(state.size()));
  }
}

void FileExchange::share(std::span<const fem::Mat2> F_trial, bool tangent,
                         std::span<PointResult> results) {
  const std::size_t n = F_trial.size();
  const long long id = next_request_++;
  // The split: equal planned cost per part (the DEM steps each point's trial F asks for, known
  // here before any REV runs), so that every part finishes at about the same time.
  // With REV servers the split changes only at a commit (rebalance_servers): each server keeps
  // its points' states.
  const std::vector<std::size_t> offsets =
      options_.servers ? server_offsets(n)
                       : balanced_ranges(n, options_.parts, planned_costs(F_trial, tangent));
  last_F_.assign(F_trial.begin(), F_trial.end());
  // The servers start with the first request (the exchange folders exist by then), before any
  // HDF5 file of it is open.
  if (options_.servers) options_.servers->ensure_started();
  {
    const std::filesystem::path path = folder() / request_name(id);
    h5::Writer w(path, kRequestFormat, kExchangeFormatVersion);
    w.attribute("request", static_cast<double>(id));
    w.attribute("base", static_cast<double>(base_));
    w.attribute("tangent", tangent ? 1.0 : 0.0);
    w.attribute("n_points", static_cast<double>(n));
    w.attribute("parts", options_.parts);
    w.string_attribute("material", material_);
    w.attribute("initial_states", static_cast<double>(initial_states_));
    if (options_.servers) {
      w.attribute("servers", 1.0);
      w.string_attribute("session", options_.servers->session());
      if (moving_gather_ >= 0) {
        w.attribute("states_gather", static_cast<double>(moving_gather_));
        w.uint64s("states_offsets",
                  std::vector<std::uint64_t>(moving_offsets_.begin(), moving_offsets_.end()));
      }
    }
    write_law(w, law_);
    w.uint64s("part_offsets", std::vector<std::uint64_t>(offsets.begin(), offsets.end()));
    std::vector<double> F;
    F.reserve(4 * n);
    for (const fem::Mat2& f : F_trial)
      for (double v : flat(f)) F.push_back(v);
    w.doubles("F", F, n, 4);
    w.commit();
  }
  last_request_ = id;
  if (!options_.launch.empty()) {
    std::string command = options_.launch;
    command = substitute(command, "{request}", (folder() / request_name(id)).string());
    command = substitute(command, "{parts}", std::to_string(options_.parts));
    command = substitute(command, "{exchange}", options_.directory.string());
    command = substitute(command, "{material}", material_);
    const int status = std::system(command.c_str());
    if (status != 0)
      throw std::runtime_error("file exchange: launch command failed (status " +
                               std::to_string(status) + "): " + command);
  }
  // Gather the parts (waiting for them when someone else runs the REV tools).
  const auto deadline = wait_deadline(options_.wait_seconds);
  for (int part = 0; part < options_.parts; ++part) {
    const std::size_t first = offsets[part], count = offsets[part + 1] - first;
    if (count == 0) continue;
    const std::filesystem::path path = folder() / response_name(id, part, options_.parts);
    wait_for(path, part, deadline);
    const h5::Reader r(path, kResponseFormat, kExchangeFormatVersion);
    if (static_cast<long long>(r.attribute("request")) != id ||
        static_cast<std::size_t>(r.attribute("first")) != first)
      throw std::runtime_error(path.string() + ": answers another request or range");
    const std::vector<double> records = r.doubles("records", count, kPointRecordSize);
    const std::string failures = r.string_attribute("failures");
    for (std::size_t k = 0; k < count; ++k) {
      results[first + k] = unpack_point_result(
          std::span<const double>(records).subspan(k * kPointRecordSize, kPointRecordSize));
      if (!results[first + k].failure.empty() && !failures.empty())
        results[first + k].failure = failures;
    }
  }
  if (options_.servers) {
    // What each point cost (the split of the next commit), as MpiExchange measures it.
    last_cost_.resize(n);
    for (std::size_t q = 0; q < n; ++q)
      last_cost_[q] = static_cast<double>(results[q].dem_steps) +
                      (tangent && law_.tangent == TangentKind::condensed
                           ? kCondensedStepsPerGrain * grains_[q % grains_.size()]
                           : 0.0);
    // Every server has its new points' states now.
    if (moving_gather_ >= 0) {
      for (int part = 0; part < options_.parts; ++part)
        std::filesystem::remove(folder() / states_name(moving_gather_, part, options_.parts));
      moving_gather_ = -1;
    }
  }
}

const std::vector<std::size_t>& FileExchange::server_offsets(std::size_t n) {
  if (server_offsets_.empty() || server_offsets_.back() != n)
    server_offsets_ = balanced_ranges(n, options_.parts, {});
  return server_offsets_;
}

// At a commit: move points between the servers when the split balanced by the last request's
// DEM steps makes the slowest server faster by more than kServerRebalanceGain. The servers
// write the base's states (a gather); the next request names it, and the servers whose points
// changed read their new points' states from those files.
void FileExchange::rebalance_servers() {
  const std::size_t n = last_cost_.size();
  if (n == 0 || moving_gather_ >= 0) return;
  const std::vector<std::size_t> current = server_offsets(n);
  const std::vector<std::size_t> next = balanced_ranges(n, options_.parts, last_cost_);
  const auto slowest = [&](const std::vector<std::size_t>& offsets) {
    double worst = 0.0;
    for (int part = 0; part < options_.parts; ++part) {
      double sum = 0.0;
      for (std::size_t q = offsets[part]; q < offsets[part + 1]; ++q)
        sum += std::max(last_cost_[q], 1.0);
      worst = std::max(worst, sum);
    }
    return worst;
  };
  if (next == current || slowest(next) >= (1.0 - kServerRebalanceGain) * slowest(current)) return;
  moving_offsets_ = current;
  moving_gather_ = request_gather(moving_offsets_);
  server_offsets_ = next;
  ++rebalances_;
}

void FileExchange::committed(std::vector<dem::RevState>&) {
  base_ = last_request_;
  if (!last_F_.empty()) converged_F_ = last_F_;
  // Only the base's files are needed from now on.
  for (const auto& entry : std::filesystem::directory_iterator(folder())) {
    const std::string name = entry.path().filename().string();
    long long id = -1;
    if (std::sscanf(name.c_str(), "request-%lld.h5", &id) == 1 ||
        std::sscanf(name.c_str(), "response-%lld-", &id) == 1)
      if (id != base_) std::filesystem::remove(entry.path());
  }
  if (options_.servers) rebalance_servers();
}

void FileExchange::restored(const std::vector<dem::RevState>& converged) {
  // Point q starts from initial-(q % k).h5 (base_states): with k = n, from its own file. REV
  // servers read the initial files once: they must not be running yet.
  if (options_.servers && options_.servers->started())
    throw std::logic_error("file exchange: a restart after the REV servers started");
  gathered_base_ = -2;
  server_offsets_.clear();
  moving_offsets_.clear();
  last_cost_.clear();
  moving_gather_ = -1;
  for (const auto& entry : std::filesystem::directory_iterator(folder()))
    std::filesystem::remove(entry.path());
  for (std::size_t q = 0; q < converged.size(); ++q)
    dem::save_rev((folder() / ("initial-" + std::to_string(q) + ".h5")).string(), converged[q]);
  initial_states_ = converged.size();
  base_ = -1;
  last_request_ = -1;
  plan_from(converged);
}

void FileExchange::gather_states(std::vector<dem::RevState>& converged) {
  if (base_ < 0) return;  // the initial states are the material's own
  if (!options_.servers) {
    const BaseStates base(folder(), base_, 0, converged.size(), initial_states_);
    for (std::size_t q = 0; q < converged.size(); ++q) converged[q] = base.state(q);
    return;
  }
  // The servers hold the states: ask for them (gather-G.h5), read their answers, remove both.
  // A second gather of the same base (the checkpoint and the run's final outputs) is a copy.
  if (gathered_base_ == base_ && gathered_.size() == converged.size()) {
    converged = gathered_;
    return;
  }
  // A commit that moved points between the servers has the base's states in files already.
  const bool moving = moving_gather_ >= 0;
  std::vector<std::size_t> offsets = moving ? moving_offsets_ : server_offsets(converged.size());
  const long long id = moving ? moving_gather_ : request_gather(offsets);
  std::vector<BaseStates::PartFile> files;
  for (int part = 0; part < options_.parts; ++part)
    if (offsets[part + 1] > offsets[part])
      files.push_back({folder() / states_name(id, part, options_.parts), kStatesFormat,
                       offsets[part], offsets[part + 1]});
  const BaseStates base(
      files, 0, converged.size(),
      folder().string() + ": the servers' states of request " + std::to_string(base_));
  for (std::size_t q = 0; q < converged.size(); ++q) converged[q] = base.state(q);
  gathered_ = converged;
  gathered_base_ = base_;
  if (!moving)  // (a move's files go when the servers have read them, in share)
    for (const auto& file : files) std::filesystem::remove(file.path);
}

long long FileExchange::request_gather(const std::vector<std::size_t>& offsets) {
  const long long id = next_gather_++;
  const std::filesystem::path gather = folder() / gather_name(id);
  {
    h5::Writer w(gather, kGatherFormat, kExchangeFormatVersion);
    w.attribute("gather", static_cast<double>(id));
    w.attribute("base", static_cast<double>(base_));
    w.attribute("parts", options_.parts);
    w.string_attribute("session", options_.servers->session());
    w.uint64s("part_offsets", std::vector<std::uint64_t>(offsets.begin(), offsets.end()));
    w.commit();
  }
  const auto deadline = wait_deadline(options_.wait_seconds);
  for (int part = 0; part < options_.parts; ++part) {
    if (offsets[part + 1] == offsets[part]) continue;
    const std::filesystem::path path = folder() / states_name(id, part, options_.parts);
    wait_for(path, part, deadline);
    const h5::Reader r(path, kStatesFormat, kExchangeFormatVersion);
    if (static_cast<long long>(r.attribute("base")) != base_)
      throw std::runtime_error(path.string() + ": the states of another request");
  }
  std::filesystem::remove(gather);
  return id;
}

void FileExchange::wait_for(const std::filesystem::path& path, int part,
                            std::chrono::steady_clock::time_point deadline) {
  const auto started = std::chrono::steady_clock::now();
  auto checked = started;
  while (!std::filesystem::exists(path)) {
    // The servers' health every 0.1 s (a directory scan and a waitpid).
    if (options_.servers && std::chrono::steady_clock::now() - checked > kServerCheckPeriod) {
      checked = std::chrono::steady_clock::now();
      // Any server's error (this part's, or one started with the wrong part count) ends the run.
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(options_.directory, ec)) {
        // (Not the .tmp of one being written: write_text_atomically renames it when whole.)
        if (entry.path().filename().string().rfind("error-part-", 0) != 0 ||
            entry.path().extension() != ".txt")
          continue;
        std::ifstream in(entry.path());
        std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        while (!message.empty() && message.back() == '\n') message.pop_back();
        throw std::runtime_error("REV server failed (" + entry.path().string() + "): " + message +
                                 " (waiting for part " + std::to_string(part) + " of " +
                                 std::to_string(options_.parts) + ")");
      }
      options_.servers->check_running();
    }
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error("file exchange: no " + path.string() + " after " +
                               std::to_string(options_.wait_seconds) + " s");
    std::this_thread::sleep_for(poll_interval(std::chrono::steady_clock::now() - started));
  }
}

// ---- the one-shot REV tool's side (femdem-rev --request) ----

PartReport evaluate_request_part(const std::filesystem::path& request_path, int part, int parts,
                                 int threads) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  };
  auto phase_start = Clock::now();
  const Request request = read_request(request_path, true);
  if (parts != request.parts)
    throw std::runtime_error(request_path.string() + ": the request is split in " +
                             std::to_string(request.parts) + " parts, not " +
                             std::to_string(parts) + " (--part i/" + std::to_string(request.parts) +
                             ")");
  if (part < 0 || part >= parts)
    throw std::runtime_error("--part: index " + std::to_string(part) + " not in 0.." +
                             std::to_string(parts - 1));
  if (request.servers)
    throw std::runtime_error(request_path.string() +
                             ": written for REV servers (femdem run --servers), whose memory "
                             "holds the REV states: serve it with femdem-rev --serve");
  const std::filesystem::path folder = request_path.parent_path();
  PartReport report;
  report.first = request.offsets[part];
  report.count = request.offsets[part + 1] - report.first;
  report.response = folder / response_name(request.id, part, parts);
  const BaseStates base(folder, request.base, report.first, report.count, request.initial_states);
  report.read_s = seconds_since(phase_start);
  phase_start = Clock::now();
  // Each task decodes its point's converged state, evaluates it, keeps the trial state.
  ThreadPool pool(threads);
  const Evaluated evaluated = evaluate_range(request, report.first, report.count, pool,
                                             [&base](std::size_t k) { return base.state(k); });
  report.evaluate_s = seconds_since(phase_start);
  phase_start = Clock::now();
  report.dem_steps = write_response(report.response, request.id, part, parts, report.first,
                                    evaluated, &evaluated.trials, pool, report.failures);
  report.write_s = seconds_since(phase_start);
  return report;
}

// ---- the REV servers' side (femdem-rev --serve; RevServers in rev_servers.cpp starts them) ----

namespace {
// What a REV server keeps of one material (one folder of the exchange) between requests: the
// converged states of its points (after request `base`; -1: the initial REVs) and the trial
// states of the last request it answered (`trial`), which become the converged ones when a
// request names it as its base (the FEM committed it).
struct ServedMaterial {
  long long next_request = 0, next_gather = 0;
  long long base = -2, trial = -2;  // -2: none yet
  std::size_t first = 0, count = 0;
  std::vector<dem::RevState> converged, trials;
  // The last request's answer besides its trial states (`trials`): its results, its F, whether
  // it had tangents, and the base it was computed from — answered again for points asked at the
  // same F from that base.
  std::vector<PointResult> last_results;
  std::vector<double> last_F;
  bool last_tangent = false;
  long long last_base = -3;
};

// A request or gather of another session: a later run took over the folder, this server ends.
struct Superseded {};

std::string read_session(const std::filesystem::path& directory) {
  std::ifstream in(directory / "session");
  std::string session;
  std::getline(in, session);
  return session;
}

// One request for a server: returns the DEM steps.
std::uint64_t serve_request(const std::filesystem::path& path, const std::string& session,
                            ServedMaterial& m, int part, int parts, ThreadPool& pool,
                            ServeReport& report) {
  using Clock = std::chrono::steady_clock;
  auto start = Clock::now();
  const auto lap = [&start] {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - start).count();
    start = now;
    return s;
  };
  const Request request = read_request(path, true);
  if (!request.servers)
    throw std::runtime_error(path.string() +
                             ": not written for REV servers (femdem run --servers): evaluate it "
                             "with femdem-rev --request");
  if (request.session != session) throw Superseded{};
  if (request.parts != parts)
    throw std::runtime_error(path.string() + ": the request is split in " +
                             std::to_string(request.parts) + " parts, this server is part " +
                             std::to_string(part) + "/" + std::to_string(parts));
  const std::size_t first = request.offsets[part], count = request.offsets[part + 1] - first;
  const bool same_points = first == m.first && count == m.count;
  if (request.states_gather >= 0 && !same_points) {
    // The FEM moved points between the servers at its commit (FileExchange::rebalance_servers):
    // this server's points changed, and the base's states of all of them are in the gather's
    // files, one per part of the split they had.
    std::vector<BaseStates::PartFile> files;
    for (int j = 0; j < parts; ++j) {
      if (request.states_offsets[j + 1] == request.states_offsets[j]) continue;
      files.push_back({path.parent_path() / states_name(request.states_gather, j, parts),
                       kStatesFormat, request.states_offsets[j], request.states_offsets[j + 1]});
      const h5::Reader r(files.back().path, kStatesFormat, kExchangeFormatVersion);
      if (static_cast<long long>(r.attribute("base")) != request.base)
        throw std::runtime_error(files.back().path.string() + ": not the states of request " +
                                 std::to_string(request.base) + ", which " + path.string() +
                                 " is based on");
    }
    const BaseStates moved(
        files, first, count,
        path.string() + ": the states of gather " + std::to_string(request.states_gather));
    m.converged.resize(count);
    pool.parallel_for(count, [&](std::size_t k) { m.converged[k] = moved.state(k); });
    m.base = request.base;
    m.trials.clear();
    m.last_base = -3;  // the last answer was for other points
    m.trial = -2;
    ++report.moves;
  } else if (request.base == -1) {
    // The initial REVs: written by the FEM before it started the servers, so read once.
    if (m.base != -1 || !same_points) {
      const BaseStates initial(path.parent_path(), -1, first, count, request.initial_states);
      m.converged.resize(count);
      for (std::size_t k = 0; k < count; ++k) m.converged[k] = initial.state(k);
      m.base = -1;
    }
  } else if (request.base == m.trial && same_points) {
    m.converged = std::move(m.trials);
    m.base = m.trial;
  } else if (request.base != m.base || !same_points) {
    throw std::runtime_error(path.string() + ": based on request " + std::to_string(request.base) +
                             ", whose states this server does not hold (it holds requests " +
                             std::to_string(m.base) + " and " + std::to_string(m.trial) +
                             " for points " + std::to_string(m.first) + ".." +
                             std::to_string(m.first + m.count) + ")");
  }
  m.first = first;
  m.count = count;
  report.read_s += lap();
  // (After a commit `trials` became `converged`: the base differs from last_base then.)
  const bool reuse = same_points && m.last_base == request.base && m.base == request.base &&
                     m.last_results.size() == count && m.trials.size() == count &&
                     m.last_tangent == request.tangent;
  const PreviousAnswer previous{m.last_F, m.last_results, m.trials};
  Evaluated evaluated = evaluate_range(
      request, first, count, pool,
      [&m](std::size_t k) -> const dem::RevState& { return m.converged[k]; },
      reuse ? &previous : nullptr);
  report.evaluate_s += lap();
  std::uint64_t reused_steps = 0;
  for (std::size_t k = 0; k < count; ++k)
    if (evaluated.answered_again[k]) {
      ++report.reused;
      reused_steps += evaluated.results[k].dem_steps;
    }
  int failures = 0;
  const std::uint64_t steps =
      write_response(path.parent_path() / response_name(request.id, part, parts), request.id, part,
                     parts, first, evaluated, nullptr, pool, failures) -
      reused_steps;
  m.trials = std::move(evaluated.trials);
  m.last_results = std::move(evaluated.results);
  m.last_F.assign(request.F.begin() + 4 * first, request.F.begin() + 4 * (first + count));
  m.last_tangent = request.tangent;
  m.last_base = request.base;
  m.trial = request.id;
  report.write_s += lap();
  return steps;
}

// One gather: the states of the request the FEM names (its base) into states-G-part-I-of-K.h5.
void serve_gather(const std::filesystem::path& path, const std::string& session, long long id,
                  const ServedMaterial& m, int part, int parts, ThreadPool& pool) {
  const h5::Reader r(path, kGatherFormat, kExchangeFormatVersion);
  if (r.string_attribute("session") != session) throw Superseded{};
  const long long base = static_cast<long long>(bounded(r, "base", 0, 1e15, true));
  if (static_cast<int>(bounded(r, "parts", 1, 1e6, true)) != parts)
    throw std::runtime_error(path.string() + ": not split in " + std::to_string(parts) + " parts");
  const std::vector<std::uint64_t> offsets =
      r.uint64s("part_offsets", static_cast<std::size_t>(parts) + 1);
  if (offsets[part + 1] == offsets[part]) return;  // no points here: the FEM waits for none
  const std::vector<dem::RevState>* states = base == m.trial  ? &m.trials
                                             : base == m.base ? &m.converged
                                                              : nullptr;
  if (!states || offsets[part] != m.first || offsets[part + 1] - offsets[part] != m.count)
    throw std::runtime_error(path.string() + ": asks for the states of request " +
                             std::to_string(base) + " for points " + std::to_string(offsets[part]) +
                             "..; this server holds requests " + std::to_string(m.base) + " and " +
                             std::to_string(m.trial) + " for points " + std::to_string(m.first) +
                             "..");
  h5::Writer w(path.parent_path() / states_name(id, part, parts), kStatesFormat,
               kExchangeFormatVersion);
  w.attribute("gather", static_cast<double>(id));
  w.attribute("base", static_cast<double>(base));
  w.attribute("part", part);
  w.attribute("parts", parts);
  w.attribute("first", static_cast<double>(m.first));
  w.attribute("count", static_cast<double>(m.count));
  write_states(w, *states, pool);
  w.commit();
}
}  // namespace

ServeReport serve_requests(const std::filesystem::path& directory, int part, int parts, int threads,
                           double idle_exit_s) {
  if (parts < 1 || part < 0 || part >= parts)
    throw std::invalid_argument("serve_requests: part " + std::to_string(part) + " of " +
                                std::to_string(parts));
  ServeReport report;
  ThreadPool pool(threads);
  std::map<std::string, ServedMaterial> materials;
  const std::filesystem::path error_file =
      directory / ("error-part-" + std::to_string(part) + "-of-" + std::to_string(parts) + ".txt");
  auto idle_since = std::chrono::steady_clock::now(), session_checked = idle_since;
  const auto idle_for = [&idle_since] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - idle_since).count();
  };
  // The session of the run that started this server (written before it started; a server
  // started by hand may come first and waits).
  std::string session;
  while ((session = read_session(directory)).empty()) {
    if (idle_for() > idle_exit_s) return report;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  try {
    for (;;) {
      if (std::filesystem::exists(directory / "stop")) return report;
      bool answered = false;
      std::error_code ec;
      for (const auto& entry : std::filesystem::directory_iterator(directory, ec)) {
        if (!entry.is_directory()) continue;
        const std::filesystem::path folder = entry.path();
        ServedMaterial& m = materials[folder.filename().string()];
        const std::filesystem::path gather = folder / gather_name(m.next_gather);
        if (std::filesystem::exists(gather)) {
          serve_gather(gather, session, m.next_gather++, m, part, parts, pool);
          ++report.gathers;
          answered = true;
        }
        const std::filesystem::path request = folder / request_name(m.next_request);
        if (std::filesystem::exists(request)) {
          report.dem_steps += serve_request(request, session, m, part, parts, pool, report);
          ++m.next_request;
          ++report.requests;
          answered = true;
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (answered) {
        idle_since = now;
        continue;
      }
      if (idle_for() > idle_exit_s) return report;
      if (now - session_checked > std::chrono::milliseconds(500)) {
        if (read_session(directory) != session) return report;  // a later run's folder
        session_checked = now;
      }
      std::this_thread::sleep_for(poll_interval(now - idle_since));
    }
  } catch (const Superseded&) {
    return report;
  } catch (const std::exception& e) {
    // Written whole, then renamed: femdem run polls for this file and reads it at once. On a
    // full disk there is no error file (femdem run sees the server end): the error itself goes on.
    try {
      fem::write_text_atomically(error_file, std::string(e.what()) + "\n");
    } catch (const std::exception&) {
    }
    throw;
  }
}

}  // namespace femdem::couple
