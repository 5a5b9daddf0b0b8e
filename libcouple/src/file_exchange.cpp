#include "femdem/couple/file_exchange.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include <Eigen/SVD>

#include "femdem/couple/thread_pool.hpp"
#include "femdem/dem/rev_io.hpp"
#include "h5_file.hpp"

namespace femdem::couple {

namespace {
const char* kRequestFormat = "femdem-exchange-request";
const char* kResponseFormat = "femdem-exchange-response";

std::vector<double> flat(const fem::Mat2& m) {
  return {m(0, 0), m(0, 1), m(1, 0), m(1, 1)};
}

void replace_all(std::string& s, const std::string& key, const std::string& value) {
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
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
  std::vector<std::uint64_t> offsets;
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
  q.offsets = r.uint64s("part_offsets", static_cast<std::size_t>(q.parts) + 1);
  if (q.offsets.front() != 0 || q.offsets.back() != q.n_points ||
      !std::is_sorted(q.offsets.begin(), q.offsets.end()))
    throw std::runtime_error(path.string() + ": 'part_offsets' must increase from 0 to n_points");
  q.law = read_law(r);
  if (with_F) {
    q.F = r.doubles("F", q.n_points, 4);
    for (double v : q.F)
      if (!std::isfinite(v))
        throw std::runtime_error(path.string() + ": dataset 'F' has a non-finite value");
  }
  return q;
}

// Converged states of points [first, first + count) after request `base` of `folder`.
std::vector<dem::RevState> base_states(const std::filesystem::path& folder, long long base,
                                       std::size_t first, std::size_t count,
                                       std::size_t initial_states) {
  std::vector<dem::RevState> states;
  states.reserve(count);
  if (base < 0) {  // point q starts from initial-(q % k).h5, as in RevMaterial::initialize
    std::vector<dem::RevState> initial;
    for (std::size_t k = 0; k < std::min(initial_states, count); ++k) {
      const std::size_t which = (first + k) % initial_states;
      initial.push_back(
          dem::load_rev((folder / ("initial-" + std::to_string(which) + ".h5")).string()));
      initial.back().track_energy = false;  // as RevMaterial's converged states
    }
    for (std::size_t k = 0; k < count; ++k) states.push_back(initial[k % initial.size()]);
    return states;
  }
  const Request b = read_request(folder / request_name(base), false);
  for (int j = 0; j < b.parts; ++j) {
    const std::size_t lo = b.offsets[j], hi = b.offsets[j + 1];
    if (hi <= first || lo >= first + count || hi == lo) continue;
    const std::filesystem::path path = folder / response_name(base, j, b.parts);
    const h5::Reader r(path, kResponseFormat, kExchangeFormatVersion);
    const std::vector<std::uint64_t> offsets = r.uint64s("state_offsets", hi - lo + 1);
    const std::vector<double> data = r.doubles("state_data", offsets.back(), 0);
    for (std::size_t q = std::max(lo, first); q < std::min(hi, first + count); ++q) {
      std::size_t o = offsets[q - lo];
      states.push_back(read_state(data, o));
      if (o != offsets[q - lo + 1])
        throw std::runtime_error(path.string() + ": state of point " + std::to_string(q) +
                                 " has the wrong length");
    }
  }
  if (states.size() != count)
    throw std::runtime_error(folder.string() + ": the responses to request " +
                             std::to_string(base) + " do not cover points " +
                             std::to_string(first) + ".." + std::to_string(first + count - 1));
  for (auto& s : states) s.track_energy = false;
  return states;
}
}  // namespace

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
    time_step_.push_back(state.time_step);
    grains_.push_back(static_cast<double>(state.size()));
  }
}

void FileExchange::share(std::span<const fem::Mat2> F_trial, bool tangent,
                         std::span<PointResult> results) {
  const std::size_t n = F_trial.size();
  const long long id = next_request_++;
  // The split: equal planned cost per part (the DEM steps each point's trial F asks for, known
  // here before any REV runs), so that every part finishes at about the same time.
  const std::vector<std::size_t> offsets =
      balanced_ranges(n, options_.parts, planned_costs(F_trial, tangent));
  last_F_.assign(F_trial.begin(), F_trial.end());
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
    replace_all(command, "{request}", (folder() / request_name(id)).string());
    replace_all(command, "{parts}", std::to_string(options_.parts));
    replace_all(command, "{exchange}", options_.directory.string());
    replace_all(command, "{material}", material_);
    const int status = std::system(command.c_str());
    if (status != 0)
      throw std::runtime_error("file exchange: launch command failed (status " +
                               std::to_string(status) + "): " + command);
  }
  // Gather the parts (waiting for them when someone else runs the REV tools).
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.wait_seconds);
  for (int part = 0; part < options_.parts; ++part) {
    const std::size_t first = offsets[part], count = offsets[part + 1] - first;
    if (count == 0) continue;
    const std::filesystem::path path = folder() / response_name(id, part, options_.parts);
    while (!std::filesystem::exists(path)) {
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("file exchange: no " + path.string() + " after " +
                                 std::to_string(options_.wait_seconds) + " s");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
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
}

void FileExchange::restored(const std::vector<dem::RevState>& converged) {
  // Point q starts from initial-(q % k).h5 (base_states): with k = n, from its own file.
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
  converged = base_states(folder(), base_, 0, converged.size(), initial_states_);
}

PartReport evaluate_request_part(const std::filesystem::path& request_path, int part, int parts,
                                 int threads) {
  const Request request = read_request(request_path, true);
  if (parts != request.parts)
    throw std::runtime_error(request_path.string() + ": the request is split in " +
                             std::to_string(request.parts) + " parts, not " +
                             std::to_string(parts) + " (--part i/" + std::to_string(request.parts) +
                             ")");
  if (part < 0 || part >= parts)
    throw std::runtime_error("--part: index " + std::to_string(part) + " not in 0.." +
                             std::to_string(parts - 1));
  const std::filesystem::path folder = request_path.parent_path();
  PartReport report;
  report.first = request.offsets[part];
  report.count = request.offsets[part + 1] - report.first;
  report.response = folder / response_name(request.id, part, parts);
  std::vector<dem::RevState> states =
      base_states(folder, request.base, report.first, report.count, request.initial_states);
  std::vector<PointResult> results(report.count);
  ThreadPool pool(threads);
  pool.parallel_for(report.count, [&](std::size_t k) {
    const std::size_t q = report.first + k;
    fem::Mat2 F;
    F << request.F[4 * q], request.F[4 * q + 1], request.F[4 * q + 2], request.F[4 * q + 3];
    dem::RevState trial;
    results[k] = evaluate_rev_point(states[k], F, request.tangent, request.law, &trial);
    states[k] = std::move(trial);
  });
  std::vector<double> records(report.count * kPointRecordSize), state_data;
  std::vector<std::uint64_t> state_offsets{0};
  std::string failures;
  for (std::size_t k = 0; k < report.count; ++k) {
    pack_point_result(results[k],
                      std::span<double>(records).subspan(k * kPointRecordSize, kPointRecordSize));
    append_state(states[k], state_data);
    state_offsets.push_back(state_data.size());
    report.dem_steps += results[k].dem_steps;
    if (!results[k].failure.empty()) {
      ++report.failures;
      if (failures.empty())
        failures = "point " + std::to_string(report.first + k) + ": " + results[k].failure;
    }
  }
  h5::Writer w(report.response, kResponseFormat, kExchangeFormatVersion);
  w.attribute("request", static_cast<double>(request.id));
  w.attribute("part", part);
  w.attribute("parts", parts);
  w.attribute("first", static_cast<double>(report.first));
  w.attribute("count", static_cast<double>(report.count));
  w.string_attribute("failures", failures);
  w.doubles("records", records, report.count, kPointRecordSize);
  w.uint64s("state_offsets", state_offsets);
  w.doubles("state_data", state_data, state_data.size(), 0);
  w.commit();
  return report;
}

}  // namespace femdem::couple
