// Checkpoint files and their manifest (docs/restart.md).
#include "femdem/couple/checkpoint.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "femdem/fem/results.hpp"
#include "h5_file.hpp"

namespace femdem::couple {

namespace {

std::filesystem::path folder_of(const std::filesystem::path& out_dir) {
  return out_dir / "checkpoints";
}
std::filesystem::path manifest_of(const std::filesystem::path& out_dir) {
  return folder_of(out_dir) / "manifest.txt";
}
std::string file_name(int increment) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.h5", increment);
  return name;
}

// Test hook (tests/restart): FEMDEM_TEST_KILL_IN_CHECKPOINT="N" kills this process with SIGKILL
// halfway through writing its N-th checkpoint file, "N:manifest" after the file is in place but
// before the manifest names it — the two moments a crash must not cost the previous checkpoint.
bool hook_fires(int count, const char* moment) {
  const char* hook = std::getenv("FEMDEM_TEST_KILL_IN_CHECKPOINT");
  if (!hook) return false;
  const int wanted = std::atoi(hook);
  const char* colon = std::strchr(hook, ':');
  const char* at = colon ? colon + 1 : "data";
  return wanted == count && std::strcmp(at, moment) == 0;
}
void maybe_die(int count, const char* moment) {
  if (hook_fires(count, moment)) std::raise(SIGKILL);
}
// The "data" moment: the file is built in memory, so the kill comes while its bytes go to disk,
// half of them under the temporary name (as a kill inside write_file_atomically leaves them).
void maybe_die_writing(int count, const std::filesystem::path& temporary,
                       const std::string& image) {
  if (!hook_fires(count, "data")) return;
  std::ofstream(temporary, std::ios::binary)
      .write(image.data(), static_cast<std::streamsize>(image.size() / 2));
  std::raise(SIGKILL);
}

void put_matrices(h5::Writer& w, const char* name, const std::vector<fem::Mat2>& m) {
  std::vector<double> flat;
  flat.reserve(4 * m.size());
  for (const auto& a : m) flat.insert(flat.end(), {a(0, 0), a(0, 1), a(1, 0), a(1, 1)});
  w.doubles(name, flat, m.size(), 4);
}
std::vector<fem::Mat2> get_matrices(const h5::Reader& r, const char* name, std::size_t n) {
  const std::vector<double> flat = r.doubles(name, n, 4);
  std::vector<fem::Mat2> m(n);
  for (std::size_t i = 0; i < n; ++i)
    m[i] << flat[4 * i], flat[4 * i + 1], flat[4 * i + 2], flat[4 * i + 3];
  return m;
}
void put_vector(h5::Writer& w, const char* name, const Eigen::VectorXd& v) {
  w.doubles(name, std::vector<double>(v.data(), v.data() + v.size()), v.size(), 0);
}
Eigen::VectorXd get_vector(const h5::Reader& r, const char* name, std::size_t n) {
  const std::vector<double> d = r.doubles(name, n, 0);
  return Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
}
// A count stored as an attribute: a non-negative integer below `limit`.
std::size_t count_attribute(const h5::Reader& r, const char* name, double limit) {
  const double v = r.attribute(name);
  if (!(v >= 0 && v <= limit) || v != static_cast<double>(static_cast<long long>(v)))
    throw std::runtime_error(r.path().string() + ": attribute '" + name +
                             "' must be a non-negative integer, is " + std::to_string(v));
  return static_cast<std::size_t>(v);
}

// The checkpoint a fallback resumed from (read_latest_checkpoint): kept by the next clean-up,
// though the manifest names the damaged one.
std::string& resumed_from() {
  static std::string name;
  return name;
}

struct Manifest {
  std::string latest;
  int increment = -1;
  bool complete = false;
};

std::optional<Manifest> read_manifest(const std::filesystem::path& out_dir) {
  const std::filesystem::path path = manifest_of(out_dir);
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  Manifest m;
  std::string line;
  bool format_ok = false;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find(" = ");
    if (eq == std::string::npos)
      throw std::runtime_error(path.string() + ": line '" + line + "' is not 'key = value'");
    const std::string key = line.substr(0, eq), value = line.substr(eq + 3);
    if (key == "format")
      format_ok =
          value == std::string(kCheckpointFormat) + " " + std::to_string(kCheckpointVersion);
    else if (key == "latest")
      m.latest = value;
    else if (key == "increment")
      m.increment = std::atoi(value.c_str());
    else if (key == "complete")
      m.complete = value == "true";
  }
  if (!format_ok)
    throw std::runtime_error(path.string() + ": expected 'format = " + kCheckpointFormat + " " +
                             std::to_string(kCheckpointVersion) + "'");
  if (m.latest.empty() || m.latest.find('/') != std::string::npos)
    throw std::runtime_error(path.string() + ": key 'latest' must name a file of " +
                             folder_of(out_dir).string());
  return m;
}

void write_manifest(const std::filesystem::path& out_dir, const Manifest& m) {
  std::ostringstream text;
  text << "# The latest complete checkpoint of this run (femdem run --resume, docs/restart.md)\n"
       << "format = " << kCheckpointFormat << " " << kCheckpointVersion << "\n"
       << "latest = " << m.latest << "\n"
       << "increment = " << m.increment << "\n"
       << "complete = " << (m.complete ? "true" : "false") << "\n";
  fem::write_text_atomically(manifest_of(out_dir), text.str());
}

}  // namespace

void write_checkpoint(const std::filesystem::path& out_dir, const Checkpoint& c) {
  static int written_by_this_process = 0;
  const int count = ++written_by_this_process;
  const std::filesystem::path folder = folder_of(out_dir);
  std::filesystem::create_directories(folder);
  const fem::SolverState& s = c.solver;
  const std::string name = file_name(s.increments);
  {
    h5::Writer w(folder / name, kCheckpointFormat, kCheckpointVersion);
    w.string_attribute("scene_text", c.scene_text);
    w.string_attribute("scene_path", c.scene_path);
    w.attribute("peak_q_over_s2", c.peak_q_over_s2);
    w.attribute("eps11_at_peak", c.eps11_at_peak);
    w.attribute("newton_iterations", c.newton_iterations);
    w.attribute("secant_off", c.secant_off ? 1.0 : 0.0);
    w.attribute("wall_s", c.wall_s);
    w.attribute("time", s.time);
    w.attribute("increments", s.increments);
    w.attribute("n_unknowns", static_cast<double>(s.solution.size()));
    w.attribute("n_points", static_cast<double>(s.F.size()));
    put_vector(w, "solution", s.solution);
    put_vector(w, "reaction_force", s.reaction_force);
    put_matrices(w, "F", s.F);
    put_matrices(w, "P", s.P);
    w.attribute("n_materials", static_cast<double>(s.material_states.size()));
    for (std::size_t k = 0; k < s.material_states.size(); ++k) {
      const std::string dataset = "material_" + std::to_string(k);
      w.attribute((dataset + "_size").c_str(), static_cast<double>(s.material_states[k].size()));
      w.doubles(dataset.c_str(), s.material_states[k], s.material_states[k].size(), 0);
    }
    w.string_attribute("stage_name", s.stage_name);
    w.attribute("stage_time", s.stage_time);
    w.attribute("next_dt", s.next_dt);
    w.attribute("cuts", s.cuts);
    w.attribute("has_stage_start", s.stage_start_solution.size() > 0 ? 1 : 0);
    if (s.stage_start_solution.size() > 0)
      put_vector(w, "stage_start_solution", s.stage_start_solution);
    w.attribute("predictor_dt", s.predictor_dt);  // < 0 after a path-following snap-back
    if (s.predictor_dt != 0) put_vector(w, "predictor_du", s.predictor_du);
    w.attribute("path_nominal", s.path_nominal);
    w.attribute("path_next", s.path_next);
    w.attribute("path_ending", s.path_ending ? 1 : 0);
    w.attribute("stage_increments", s.stage_increments);
    w.attribute("last_accepted_at_floor", s.last_accepted_at_floor ? 1 : 0);
    w.attribute("factorized_tangent_size", static_cast<double>(s.factorized_tangent.size()));
    if (!s.factorized_tangent.empty())
      w.doubles("factorized_tangent", s.factorized_tangent, s.factorized_tangent.size(), 0);
    const std::filesystem::path temporary = w.temporary();
    const std::string image = w.close_to_image();
    maybe_die_writing(count, temporary, image);
    fem::write_file_atomically(folder / name, image, temporary);
  }
  maybe_die(count, "manifest");
  const std::optional<Manifest> previous = read_manifest(out_dir);
  try {
    write_manifest(out_dir, {name, s.increments, false});
  } catch (...) {
    // The manifest still names the previous checkpoint: the new file is nobody's (unless it
    // replaced the previous one itself, a rerun of the same increment).
    if (!previous || previous->latest != name) std::filesystem::remove(folder / name);
    throw;
  }
  // Keep the new checkpoint and the one before it; everything else goes (older checkpoints and
  // temporary files of interrupted writes).
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string file = entry.path().filename().string();
    if (file == name || file == "manifest.txt" || (previous && file == previous->latest) ||
        file == resumed_from())
      continue;
    std::filesystem::remove(entry.path());
  }
  resumed_from().clear();
}

namespace {

// The checkpoint in `path`, which must be of `increment`; throws std::runtime_error naming the
// file when it is unreadable, of another format or version, or inconsistent.
Checkpoint read_checkpoint_file(const std::filesystem::path& path, int increment) {
  const h5::Reader r(path, kCheckpointFormat, kCheckpointVersion);
  Checkpoint c;
  fem::SolverState& s = c.solver;
  c.scene_text = r.string_attribute("scene_text");
  c.scene_path = r.string_attribute("scene_path");
  c.peak_q_over_s2 = r.attribute("peak_q_over_s2");
  c.eps11_at_peak = r.attribute("eps11_at_peak");
  c.newton_iterations = static_cast<int>(count_attribute(r, "newton_iterations", 1e9));
  c.wall_s = r.attribute("wall_s");
  c.secant_off = r.has_attribute("secant_off") && r.attribute("secant_off") != 0.0;
  s.time = r.attribute("time");
  s.increments = static_cast<int>(count_attribute(r, "increments", 1e9));
  if (s.increments != increment)
    throw std::runtime_error(r.path().string() + ": increment " + std::to_string(s.increments) +
                             ", expected " + std::to_string(increment));
  const std::size_t n_unknowns = count_attribute(r, "n_unknowns", 1e9);
  const std::size_t n_points = count_attribute(r, "n_points", 1e9);
  s.solution = get_vector(r, "solution", n_unknowns);
  s.reaction_force = get_vector(r, "reaction_force", n_unknowns);
  s.F = get_matrices(r, "F", n_points);
  s.P = get_matrices(r, "P", n_points);
  const std::size_t n_materials = count_attribute(r, "n_materials", 1000);
  for (std::size_t k = 0; k < n_materials; ++k) {
    const std::string dataset = "material_" + std::to_string(k);
    const std::size_t size = count_attribute(r, (dataset + "_size").c_str(), 1e12);
    s.material_states.push_back(r.doubles(dataset.c_str(), size, 0));
  }
  s.stage_name = r.string_attribute("stage_name");
  s.stage_time = r.attribute("stage_time");
  s.next_dt = r.attribute("next_dt");
  s.cuts = static_cast<int>(count_attribute(r, "cuts", 1e6));
  if (count_attribute(r, "has_stage_start", 1) == 1)
    s.stage_start_solution = get_vector(r, "stage_start_solution", n_unknowns);
  s.predictor_dt = r.attribute("predictor_dt");
  if (s.predictor_dt != 0) s.predictor_du = get_vector(r, "predictor_du", n_unknowns);
  // Path following (written since path following exists; absent: a stage without it).
  s.path_nominal = r.attribute_or("path_nominal", 0.0);
  s.path_next = r.attribute_or("path_next", 0.0);
  s.path_ending = r.attribute_or("path_ending", 0.0) != 0;
  const double stage_increments = r.attribute_or("stage_increments", 0.0);
  if (!(stage_increments >= 0 && stage_increments <= 1e9))
    throw std::runtime_error(r.path().string() + ": attribute 'stage_increments': expected 0..1e9");
  s.stage_increments = static_cast<int>(stage_increments);
  // Written since newton.stall_iterations_at_floor exists; absent: as after a converged increment.
  s.last_accepted_at_floor = r.attribute_or("last_accepted_at_floor", 0.0) != 0;
  const std::size_t tangent_size = count_attribute(r, "factorized_tangent_size", 1e12);
  if (tangent_size > 0) s.factorized_tangent = r.doubles("factorized_tangent", tangent_size, 0);
  if (!std::isfinite(c.wall_s) || !std::isfinite(s.time) || !std::isfinite(s.predictor_dt))
    throw std::runtime_error(r.path().string() + ": non-finite time");
  return c;
}

// The newest checkpoint file of the folder before `increment` (write_checkpoint keeps one):
// its increment, or -1.
int previous_checkpoint(const std::filesystem::path& out_dir, int increment) {
  int found = -1;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder_of(out_dir), ec)) {
    const std::string name = entry.path().filename().string();
    int n = -1;
    char tail = 0;
    if (std::sscanf(name.c_str(), "%d.h%c", &n, &tail) == 2 && name == file_name(n) &&
        n < increment && n > found)
      found = n;
  }
  return found;
}

}  // namespace

std::optional<Checkpoint> read_latest_checkpoint(const std::filesystem::path& out_dir) {
  const std::optional<Manifest> manifest = read_manifest(out_dir);
  if (!manifest) return std::nullopt;
  const std::filesystem::path latest = folder_of(out_dir) / manifest->latest;
  try {
    return read_checkpoint_file(latest, manifest->increment);
  } catch (const std::exception& unreadable) {
    // A damaged latest checkpoint (truncated, overwritten): the previous one is kept for this.
    const int increment = previous_checkpoint(out_dir, manifest->increment);
    if (increment < 0)
      throw std::runtime_error(std::string(unreadable.what()) + " (no earlier checkpoint in " +
                               folder_of(out_dir).string() + " to fall back to)");
    const std::filesystem::path previous = folder_of(out_dir) / file_name(increment);
    std::optional<Checkpoint> c;
    try {
      c = read_checkpoint_file(previous, increment);
    } catch (const std::exception& also) {
      throw std::runtime_error(std::string(unreadable.what()) +
                               "; the previous checkpoint is unreadable too: " + also.what());
    }
    std::cerr << "warning: the latest checkpoint is unreadable: " << unreadable.what()
              << "\nwarning: resuming from the previous checkpoint, " << previous.string()
              << " (increment " << increment << ")\n";
    // The manifest is left as it is (every MPI rank reads it): the next checkpoint keeps the
    // one used here as its previous one, and its clean-up removes the damaged file.
    resumed_from() = file_name(increment);
    return c;
  }
}

void mark_run_complete(const std::filesystem::path& out_dir) {
  std::optional<Manifest> m = read_manifest(out_dir);
  if (!m) return;
  m->complete = true;
  write_manifest(out_dir, *m);
}

bool run_complete(const std::filesystem::path& out_dir) {
  const std::optional<Manifest> m = read_manifest(out_dir);
  return m && m->complete;
}

}  // namespace femdem::couple
