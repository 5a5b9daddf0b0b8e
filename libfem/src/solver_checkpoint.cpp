// fem-run's checkpoint file: one `key count values...` entry per SolverState member, doubles in
// hexadecimal floating point (exact), strings with their byte length.
#include "femdem/fem/solver_checkpoint.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "femdem/fem/results.hpp"

namespace femdem::fem {

namespace {

class Out {
 public:
  void text(const char* key, const std::string& s) {
    out_ << key << " " << s.size() << "\n" << s << "\n";
  }
  void number(const char* key, double v) { numbers(key, &v, 1); }
  void numbers(const char* key, const double* v, std::size_t n) {
    out_ << key << " " << n;
    char buffer[40];
    for (std::size_t i = 0; i < n; ++i) {
      std::snprintf(buffer, sizeof buffer, " %a", v[i]);
      out_ << buffer;
    }
    out_ << "\n";
  }
  void vector(const char* key, const Eigen::VectorXd& v) {
    numbers(key, v.data(), static_cast<std::size_t>(v.size()));
  }
  void matrices(const char* key, const std::vector<Mat2>& m) {
    std::vector<double> flat;
    for (const auto& a : m) flat.insert(flat.end(), {a(0, 0), a(0, 1), a(1, 0), a(1, 1)});
    numbers(key, flat.data(), flat.size());
  }
  std::string str() const { return out_.str(); }

 private:
  std::ostringstream out_;
};

class In {
 public:
  In(std::string text, std::string path) : text_(std::move(text)), path_(std::move(path)) {}

  std::string text(const char* key) {
    const std::size_t n = count(key, 1ull << 32);
    if (pos_ + n + 1 > text_.size() || text_[pos_ + n] != '\n') fail(key, "truncated text");
    std::string s = text_.substr(pos_, n);
    pos_ += n + 1;
    return s;
  }
  std::vector<double> numbers(const char* key, std::size_t limit = 1ull << 34) {
    const std::size_t n = count(key, limit);
    std::vector<double> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (pos_ >= text_.size() || text_[pos_] != ' ')
        fail(key, "expected " + std::to_string(n) + " numbers");
      const char* start = text_.c_str() + pos_ + 1;
      char* end = nullptr;
      v[i] = std::strtod(start, &end);
      if (end == start) fail(key, "expected a number");
      pos_ = static_cast<std::size_t>(end - text_.c_str());
    }
    if (pos_ >= text_.size() || text_[pos_] != '\n') fail(key, "truncated line");
    ++pos_;
    return v;
  }
  double number(const char* key) {
    const std::vector<double> v = numbers(key, 1);
    if (v.size() != 1) fail(key, "expected one number");
    return v[0];
  }
  int integer(const char* key, double limit) {
    const double v = number(key);
    if (!(v >= 0 && v <= limit) || v != static_cast<double>(static_cast<long long>(v)))
      fail(key, "expected an integer in 0.." + std::to_string(static_cast<long long>(limit)));
    return static_cast<int>(v);
  }
  Eigen::VectorXd vector(const char* key) {
    const std::vector<double> d = numbers(key);
    return Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  }
  std::vector<Mat2> matrices(const char* key) {
    const std::vector<double> flat = numbers(key);
    if (flat.size() % 4 != 0) fail(key, "expected 4 numbers per matrix");
    std::vector<Mat2> m(flat.size() / 4);
    for (std::size_t i = 0; i < m.size(); ++i)
      m[i] << flat[4 * i], flat[4 * i + 1], flat[4 * i + 2], flat[4 * i + 3];
    return m;
  }
  void expect_end() {
    if (pos_ != text_.size()) throw Error(path_ + ": unexpected data after entry 'end'");
  }
  [[noreturn]] void fail(const char* key, const std::string& what) const {
    throw Error(path_ + ": entry '" + key + "': " + what + " (a truncated or foreign checkpoint)");
  }

 private:
  // "key n" at the current position; leaves the position after n (before ' ' or '\n').
  std::size_t count(const char* key, unsigned long long limit) {
    const std::string head = std::string(key) + " ";
    if (text_.compare(pos_, head.size(), head) != 0) fail(key, "missing");
    pos_ += head.size();
    const char* start = text_.c_str() + pos_;
    char* end = nullptr;
    const unsigned long long n = std::strtoull(start, &end, 10);
    if (end == start || n > limit) fail(key, "bad count");
    pos_ = static_cast<std::size_t>(end - text_.c_str());
    if (is_text_key(key)) {
      if (pos_ >= text_.size() || text_[pos_] != '\n') fail(key, "truncated");
      ++pos_;
    }
    return static_cast<std::size_t>(n);
  }
  static bool is_text_key(const std::string& key) {
    return key == "format" || key == "scene_path" || key == "scene_text" || key == "stage_name";
  }
  std::string text_, path_;
  std::size_t pos_ = 0;
};

}  // namespace

void write_solver_checkpoint(const std::filesystem::path& path, const SolverCheckpoint& c) {
  const SolverState& s = c.state;
  Out o;
  o.text("format", kSolverCheckpointFormat);
  o.text("scene_path", c.scene_path);
  o.text("scene_text", c.scene_text);
  o.number("stage", c.stage);
  o.number("time", s.time);
  o.number("increments", s.increments);
  o.vector("solution", s.solution);
  o.vector("reaction_force", s.reaction_force);
  o.matrices("F", s.F);
  o.matrices("P", s.P);
  o.number("n_materials", static_cast<double>(s.material_states.size()));
  for (const auto& m : s.material_states) o.numbers("material", m.data(), m.size());
  o.text("stage_name", s.stage_name);
  o.number("stage_time", s.stage_time);
  o.number("next_dt", s.next_dt);
  o.number("cuts", s.cuts);
  o.vector("stage_start_solution", s.stage_start_solution);
  o.vector("predictor_du", s.predictor_du);
  o.number("predictor_dt", s.predictor_dt);
  o.number("path_nominal", s.path_nominal);
  o.number("path_next", s.path_next);
  o.number("path_ending", s.path_ending ? 1 : 0);
  o.number("stage_increments", s.stage_increments);
  o.number("last_accepted_at_floor", s.last_accepted_at_floor ? 1 : 0);
  o.numbers("factorized_tangent", s.factorized_tangent.data(), s.factorized_tangent.size());
  o.number("end", 0);
  write_text_atomically(path, o.str());
}

std::optional<SolverCheckpoint> read_solver_checkpoint(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  std::ifstream file(path, std::ios::binary);
  if (!file) throw Error(path.string() + ": cannot read");
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  In in(std::move(text), path.string());
  if (in.text("format") != kSolverCheckpointFormat)
    throw Error(path.string() + ": not a " + kSolverCheckpointFormat + " file");
  SolverCheckpoint c;
  SolverState& s = c.state;
  c.scene_path = in.text("scene_path");
  c.scene_text = in.text("scene_text");
  c.stage = in.integer("stage", 1e6);
  s.time = in.number("time");
  s.increments = in.integer("increments", 1e9);
  s.solution = in.vector("solution");
  s.reaction_force = in.vector("reaction_force");
  s.F = in.matrices("F");
  s.P = in.matrices("P");
  const int n_materials = in.integer("n_materials", 1000);
  for (int k = 0; k < n_materials; ++k) s.material_states.push_back(in.numbers("material"));
  s.stage_name = in.text("stage_name");
  s.stage_time = in.number("stage_time");
  s.next_dt = in.number("next_dt");
  s.cuts = in.integer("cuts", 1e6);
  s.stage_start_solution = in.vector("stage_start_solution");
  s.predictor_du = in.vector("predictor_du");
  s.predictor_dt = in.number("predictor_dt");
  s.path_nominal = in.number("path_nominal");
  s.path_next = in.number("path_next");
  s.path_ending = in.number("path_ending") != 0;
  s.stage_increments = in.integer("stage_increments", 1e9);
  s.last_accepted_at_floor = in.number("last_accepted_at_floor") != 0;
  s.factorized_tangent = in.numbers("factorized_tangent");
  in.number("end");
  in.expect_end();
  return c;
}

}  // namespace femdem::fem
