// The scene file of `femdem run` (docs/couple.md).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "femdem/couple/biaxial.hpp"
#include "femdem/fem/yaml_check.hpp"

namespace femdem::couple {

namespace {

// The cemented contacts' strength f_c / (a sigma2), as dem::validate bounds it.
constexpr double kMaxPStar = 1e6;

// A value as one line, for messages.
std::string flow(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

struct Context {
  std::string file;
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(file + ": key '" + key + "': " + what);
  }
  void keys(const YAML::Node& node, const std::string& where,
            const std::set<std::string>& known) const {
    if (!node.IsMap()) fail(where.empty() ? "(top level)" : where, "expected a map");
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      if (!known.count(k)) {
        std::string list;
        for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
        fail(where.empty() ? k : where + "." + k, "unknown key (known: " + list + ")");
      }
    }
  }
  // `path` is the key's prefix ("law.relaxation."), so that messages give the full key.
  template <class T>
  T get(const YAML::Node& node, const std::string& path, const std::string& key, T fallback) const {
    if (!node || !node[key]) return fallback;
    try {
      return node[key].as<T>();
    } catch (const YAML::Exception&) {
      fail(path + key, "wrong type or out of range, got '" + flow(node[key]) + "'");
    }
  }
  // Finite: yaml-cpp reads .inf and .nan as numbers.
  double number(const YAML::Node& node, const std::string& path, const std::string& key,
                double fallback) const {
    const double v = get<double>(node, path, key, fallback);
    if (!std::isfinite(v)) fail(path + key, "expected a finite number");
    return v;
  }
  double positive(const YAML::Node& node, const std::string& path, const std::string& key,
                  double fallback) const {
    const double v = get<double>(node, path, key, fallback);
    if (!(v > 0.0) || !std::isfinite(v)) fail(path + key, "expected a positive finite number");
    return v;
  }
  // A length of the rectangle: squares of lengths enter the element Jacobians, which must stay
  // finite (1e100 leaves room for any unit).
  double length(const YAML::Node& node, const std::string& path, const std::string& key,
                double fallback) const {
    const double v = positive(node, path, key, fallback);
    if (v > 1e100) fail(path + key, "expected a length in (0, 1e100]");
    return v;
  }
  int integer(const YAML::Node& node, const std::string& key) const {
    try {
      return node.as<int>();
    } catch (const YAML::Exception&) {
      fail(key, "expected an integer, got '" + flow(node) + "'");
    }
  }
};

}  // namespace

namespace {
BiaxialScene parse_biaxial_scene(const YAML::Node& root, const std::filesystem::path& file);
}  // namespace

BiaxialScene load_biaxial_scene(const std::filesystem::path& file) {
  // A directory opens as a stream whose first read throws a stream error, not a YAML one.
  if (std::filesystem::is_directory(file))
    throw std::runtime_error(file.string() + ": is a directory, not a scene file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const std::exception& e) {
    throw std::runtime_error(file.string() + ": cannot read YAML: " + e.what());
  }
  fem::check_yaml_file(file.string());
  if (!root || root.IsNull()) throw std::runtime_error(file.string() + ": the scene file is empty");
  try {
    return parse_biaxial_scene(root, file);
  } catch (const YAML::Exception& e) {
    // A conversion the checks below did not foresee (a non-scalar key, ...): still name the file.
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

namespace {
BiaxialScene parse_biaxial_scene(const YAML::Node& root, const std::filesystem::path& file) {
  Context c{file.string()};
  BiaxialScene s;
  s.file = file;
  c.keys(root, "",
         {"geometry", "rev", "sigma2", "loading", "law", "newton", "imperfection", "threads",
          "log_iterations", "regularization", "path_following"});
  // Second-gradient regularization of the macro scale (docs/second-gradient.md), as in fem-run
  // scenes: none, or {type: second_gradient, D: > 0}.
  if (const YAML::Node r = root["regularization"]) {
    const std::string expected = "none or {type: second_gradient, D: a number > 0}";
    if (r.IsScalar()) {
      if (r.Scalar() != "none") c.fail("regularization", "expected " + expected);
    } else {
      c.keys(r, "regularization", {"type", "D"});
      const std::string type = c.get<std::string>(r, "regularization.", "type", "");
      if (type == "second_gradient") {
        s.regularization.type = type;
        s.regularization.D = c.positive(r, "regularization.", "D", 0.0);
      } else if (type != "none") {
        c.fail("regularization.type", "expected none or second_gradient");
      }
    }
  }
  if (const YAML::Node g = root["geometry"]) {
    c.keys(g, "geometry", {"width", "height", "nx", "ny"});
    s.width = c.length(g, "geometry.", "width", s.width);
    s.height = c.length(g, "geometry.", "height", s.height);
    s.nx = c.get<int>(g, "geometry.", "nx", s.nx);
    s.ny = c.get<int>(g, "geometry.", "ny", s.ny);
    // The product in 64 bits: nx * ny can overflow an int.
    if (s.nx < 1 || s.ny < 1 || static_cast<long long>(s.nx) * s.ny > 100000)
      c.fail("geometry.nx/ny", "expected 1..100000 elements");
  }
  const YAML::Node rev = root["rev"];
  if (!rev)
    c.fail("rev",
           "missing: give rev.file (a prepared rev.h5) or rev.config (libdem RevConfig keys)");
  c.keys(rev, "rev", {"file", "config", "seeds"});
  if (rev["seeds"] && !rev["config"])
    c.fail("rev.seeds", "needs rev.config (the REVs are prepared from it, one per seed)");
  if (rev["file"] && rev["config"]) c.fail("rev", "give either file or config, not both");
  if (rev["file"]) {
    std::filesystem::path p = c.get<std::string>(rev, "rev.", "file", "");
    if (p.is_relative()) p = file.parent_path() / p;
    s.rev_file = p;
  } else if (rev["config"]) {
    YAML::Emitter out;
    out << rev["config"];
    try {
      s.rev_config = dem::parse_rev_config(out.c_str(), file.string() + " (rev.config)");
    } catch (const std::exception& e) {
      throw std::runtime_error(e.what());
    }
    if (const YAML::Node seeds = rev["seeds"]) {
      if (!seeds.IsSequence() || seeds.size() < 1 || seeds.size() > 4096)
        c.fail("rev.seeds", "expected a list of 1..4096 non-negative integers");
      for (const YAML::Node& seed : seeds) {
        long long value = -1;
        try {
          value = seed.as<long long>();
        } catch (const std::exception&) {
        }
        if (value < 0) c.fail("rev.seeds", "expected a list of 1..4096 non-negative integers");
        s.rev_seeds.push_back(static_cast<std::uint64_t>(value));
      }
      s.rev_config.seed = s.rev_seeds.front();
    }
  } else {
    c.fail("rev", "give rev.file or rev.config");
  }
  s.sigma2 = c.positive(root, "", "sigma2", s.sigma2);
  // The scene's stress unit, and with the specimen's size its force unit: both within
  // [1e-100, 1e100] so that the stresses, the nodal forces and the squares in the residual norms
  // stay within double precision.
  if (s.sigma2 < 1e-100 || s.sigma2 > 1e100)
    c.fail("sigma2", "expected a confining stress in [1e-100, 1e100]");
  const double force_unit = s.sigma2 * std::max(s.width, s.height);
  if (force_unit < 1e-100 || force_unit > 1e100)
    c.fail("sigma2", "expected sigma2 x max(geometry.width, geometry.height) in [1e-100, 1e100]");
  if (const YAML::Node l = root["loading"]) {
    c.keys(l, "loading", {"axial_strain", "increments"});
    s.axial_strain = c.positive(l, "loading.", "axial_strain", s.axial_strain);
    if (s.axial_strain >= 0.5) c.fail("loading.axial_strain", "expected < 0.5");
    s.increments = c.get<int>(l, "loading.", "increments", s.increments);
    if (s.increments < 1) c.fail("loading.increments", "expected >= 1");
  }
  if (const YAML::Node law = root["law"]) {
    c.keys(law, "law",
           {"inertial_number", "tangent", "perturbation", "relaxation", "time_step_scale",
            "secant_tangent", "reuse", "rev_solver", "static_tolerance"});
    const std::string solver = c.get<std::string>(law, "law.", "rev_solver", "dynamic");
    if (solver == "static")
      s.law.solver = RevSolver::static_equilibrium;
    else if (solver != "dynamic")
      c.fail("law.rev_solver", "expected dynamic or static, got '" + solver + "'");
    s.law.static_tolerance = c.positive(law, "law.", "static_tolerance", s.law.static_tolerance);
    if (s.law.static_tolerance > 1e-2) c.fail("law.static_tolerance", "expected <= 1e-2");
    // A static REV has no drive: the dynamic drive's keys would be silently unused.
    if (s.law.solver == RevSolver::static_equilibrium)
      for (const char* key : {"inertial_number", "relaxation", "time_step_scale"})
        if (law[key])
          c.fail(std::string("law.") + key, "not used with law.rev_solver: static (remove it)");
    if (s.law.solver == RevSolver::dynamic && law["static_tolerance"])
      c.fail("law.static_tolerance", "used only with law.rev_solver: static");
    // (0, 2]: the range of dem-run --time-step-scale; at 2 x the default dt_fraction 0.2 the
    // loading step is 0.4 sqrt(m_min / max(kn, 3 kt)), as far as the DEM studies went.
    s.time_step_scale = c.positive(law, "law.", "time_step_scale", s.time_step_scale);
    if (s.time_step_scale > 2.0) c.fail("law.time_step_scale", "expected a number in (0, 2]");
    s.law.inertial_number = c.positive(law, "law.", "inertial_number", s.law.inertial_number);
    if (s.law.inertial_number > 0.1) c.fail("law.inertial_number", "expected <= 0.1");
    try {
      s.law.tangent =
          tangent_kind_from_string(c.get<std::string>(law, "law.", "tangent", "condensed"));
    } catch (const std::invalid_argument& e) {
      c.fail("law.tangent", e.what());
    }
    s.law.perturbation = c.positive(law, "law.", "perturbation", s.law.perturbation);
    if (const YAML::Node r = law["reuse"]) {
      if (!r.IsMap()) c.fail("law.reuse", "expected a map {along: a, across: b}");
      c.keys(r, "law.reuse", {"along", "across", "previous"});
      s.law.reuse_along = c.number(r, "law.reuse.", "along", 0.0);
      s.law.reuse_across = c.number(r, "law.reuse.", "across", 0.0);
      if (!(s.law.reuse_along >= 0.0 && s.law.reuse_along < 1.0))
        c.fail("law.reuse.along", "expected a number in [0, 1)");
      if (!(s.law.reuse_across >= 0.0 && s.law.reuse_across < 1.0))
        c.fail("law.reuse.across", "expected a number in [0, 1)");
      s.law.reuse_previous = c.number(r, "law.reuse.", "previous", 0.0);
      if (!(s.law.reuse_previous >= 0.0 && s.law.reuse_previous <= 2.0))
        c.fail("law.reuse.previous", "expected a number in [0, 2]");
    }
    if (law["secant_tangent"]) {
      const std::string mode = c.get<std::string>(law, "law.", "secant_tangent", "off");
      if (mode == "off")
        s.secant_tangent = BiaxialScene::Secant::off;
      else if (mode == "on")
        s.secant_tangent = BiaxialScene::Secant::on;
      else if (mode == "before_peak")
        s.secant_tangent = BiaxialScene::Secant::before_peak;
      else
        c.fail("law.secant_tangent", "expected off, on or before_peak, got '" + mode + "'");
    }
    if (const YAML::Node r = law["relaxation"]) {
      c.keys(r, "law.relaxation",
             {"unbalanced_tolerance", "kinetic_tolerance", "max_steps", "per_deform_step"});
      s.law.relax_per_deform_step =
          c.number(r, "law.relaxation.", "per_deform_step", s.law.relax_per_deform_step);
      if (s.law.relax_per_deform_step < 0)
        c.fail("law.relaxation.per_deform_step", "expected >= 0");
      s.law.unbalanced_tolerance =
          c.number(r, "law.relaxation.", "unbalanced_tolerance", s.law.unbalanced_tolerance);
      s.law.kinetic_tolerance =
          c.number(r, "law.relaxation.", "kinetic_tolerance", s.law.kinetic_tolerance);
      const long long steps =
          c.get<long long>(r, "law.relaxation.", "max_steps", (long long)s.law.max_relax_steps);
      if (steps < 0) c.fail("law.relaxation.max_steps", "expected >= 0");
      s.law.max_relax_steps = static_cast<std::uint64_t>(steps);
      if (s.law.unbalanced_tolerance < 0 || s.law.kinetic_tolerance < 0)
        c.fail("law.relaxation", "tolerances must be >= 0");
    }
  }
  // DEM responses are not smooth below the relaxation tolerance: looser Newton defaults.
  s.newton.residual_tolerance = 1e-3;
  // Dimensionless: in units of sigma2 x max(width, height) x 1 (stress_scale below), 1e-9 N for
  // the paper's scene (100 kPa, 0.1 m), as the former absolute 1e-9.
  s.newton.absolute_tolerance = 1e-13;
  s.newton.stress_scale = s.sigma2;
  s.newton.max_iterations = 20;
  s.newton.line_search = false;
  if (const YAML::Node n = root["newton"]) {
    c.keys(n, "newton",
           {"strategy", "residual_tolerance", "absolute_tolerance", "max_iterations", "line_search",
            "cut_factor", "min_step_fraction", "stall_iterations", "stall_accept", "anderson_depth",
            "line_search_floor", "stall_iterations_at_floor", "easy_iterations", "grow_factor"});
    try {
      s.newton.strategy =
          fem::newton_strategy_from_string(c.get<std::string>(n, "newton.", "strategy", "full"));
    } catch (const std::exception& e) {
      c.fail("newton.strategy", e.what());
    }
    s.newton.residual_tolerance =
        c.positive(n, "newton.", "residual_tolerance", s.newton.residual_tolerance);
    s.newton.absolute_tolerance =
        c.positive(n, "newton.", "absolute_tolerance", s.newton.absolute_tolerance);
    s.newton.max_iterations = c.get<int>(n, "newton.", "max_iterations", s.newton.max_iterations);
    if (s.newton.max_iterations < 1) c.fail("newton.max_iterations", "expected >= 1");
    s.newton.line_search = c.get<bool>(n, "newton.", "line_search", s.newton.line_search);
    s.newton.cut_factor = c.positive(n, "newton.", "cut_factor", s.newton.cut_factor);
    s.newton.min_step_fraction =
        c.positive(n, "newton.", "min_step_fraction", s.newton.min_step_fraction);
    s.newton.easy_iterations =
        c.get<int>(n, "newton.", "easy_iterations", s.newton.easy_iterations);
    if (s.newton.easy_iterations < 0 || s.newton.easy_iterations > 1000)
      c.fail("newton.easy_iterations", "expected 0 .. 1000");
    s.newton.grow_factor = c.number(n, "newton.", "grow_factor", s.newton.grow_factor);
    if (!(s.newton.grow_factor >= 1.0) || !std::isfinite(s.newton.grow_factor))
      c.fail("newton.grow_factor", "expected a number >= 1");
    s.newton.stall_iterations =
        c.get<int>(n, "newton.", "stall_iterations", s.newton.stall_iterations);
    if (s.newton.stall_iterations < 0 || s.newton.stall_iterations > 1000)
      c.fail("newton.stall_iterations", "expected 0 (off) .. 1000");
    s.newton.stall_iterations_at_floor =
        c.get<int>(n, "newton.", "stall_iterations_at_floor", s.newton.stall_iterations_at_floor);
    if (s.newton.stall_iterations_at_floor < 0 || s.newton.stall_iterations_at_floor > 1000)
      c.fail("newton.stall_iterations_at_floor", "expected 0 (as stall_iterations) .. 1000");
    if (s.newton.stall_iterations_at_floor > 0 && s.newton.stall_iterations == 0)
      c.fail("newton.stall_iterations_at_floor",
             "needs the cycling policy on (newton.stall_iterations >= 1)");
    if (n["stall_accept"])
      s.newton.stall_accept = c.positive(n, "newton.", "stall_accept", s.newton.stall_accept);
    if (n["line_search_floor"])
      s.newton.line_search_floor =
          c.positive(n, "newton.", "line_search_floor", s.newton.line_search_floor);
    s.newton.anderson_depth = c.get<int>(n, "newton.", "anderson_depth", s.newton.anderson_depth);
    if (s.newton.anderson_depth < 0 || s.newton.anderson_depth > 20)
      c.fail("newton.anderson_depth", "expected 0 (off) .. 20");
  }
  if (const YAML::Node im = root["imperfection"]) {
    c.keys(im, "imperfection", {"cells", "elements", "p_star"});
    s.weak_p_star = c.number(im, "imperfection.", "p_star", s.weak_p_star);
    if (!(s.weak_p_star >= 0.0 && s.weak_p_star <= kMaxPStar))
      c.fail("imperfection.p_star", "expected a number in [0, 1e6] (f_c / (a sigma2))");
    if (const YAML::Node cells = im["cells"]) {
      if (!cells.IsSequence()) c.fail("imperfection.cells", "expected a list of [i, j]");
      for (const auto& cell : cells) {
        if (!cell.IsSequence() || cell.size() != 2)
          c.fail("imperfection.cells", "expected [i, j] pairs");
        s.weak_cells.push_back(
            {c.integer(cell[0], "imperfection.cells"), c.integer(cell[1], "imperfection.cells")});
      }
    }
    if (const YAML::Node el = im["elements"]) {
      if (!el.IsSequence()) c.fail("imperfection.elements", "expected a list of element ids");
      for (const auto& e : el) {
        const int id = c.integer(e, "imperfection.elements");
        if (id < 1 || id > s.nx * s.ny)
          c.fail("imperfection.elements",
                 "element id out of range 1.." + std::to_string(s.nx * s.ny));
        s.weak_cells.push_back({(id - 1) % s.nx, (id - 1) / s.nx});  // ids count row by row from 1
      }
    }
    for (const auto& cell : s.weak_cells)
      if (cell[0] < 0 || cell[0] >= s.nx || cell[1] < 0 || cell[1] >= s.ny)
        c.fail("imperfection.cells", "cell outside the nx x ny grid");
    if (s.weak_cells.empty()) c.fail("imperfection", "give cells or elements");
  }
  // Path following of the loading stage: control none, lateral (indirect control of the lateral
  // expansion), weak_zone (of the weak cells' shortening) or arc_length.
  if (const YAML::Node pf = root["path_following"]) {
    c.keys(pf, "path_following", {"control", "increment", "max_growth", "max_increments"});
    const std::string control = c.get<std::string>(pf, "path_following.", "control", "none");
    auto& p = s.path_following;
    if (control == "lateral") {
      p.control = fem::PathControl::displacement;
      p.terms = {{"right", 0, 1.0}, {"left", 0, -1.0}};
    } else if (control == "weak_zone") {
      // The groups are the weak zone's lower and upper edges, which the driver adds to the mesh
      // (weak_zone_edge_groups): c = mean u_y below - mean u_y above, its shortening.
      if (s.weak_cells.empty())
        c.fail("path_following.control", "weak_zone needs an imperfection (its cells)");
      p.control = fem::PathControl::displacement;
      p.terms = {{"weak_bottom", 1, 1.0}, {"weak_top", 1, -1.0}};
    } else if (control == "arc_length") {
      p.control = fem::PathControl::arc_length;
    } else if (control != "none") {
      c.fail("path_following.control", "expected none, lateral, weak_zone or arc_length");
    }
    p.increment = c.number(pf, "path_following.", "increment", 0.0);
    if (!(p.increment >= 0)) c.fail("path_following.increment", "expected >= 0 (0: automatic)");
    p.max_growth = c.number(pf, "path_following.", "max_growth", 1.0);
    if (!(p.max_growth >= 1 && p.max_growth <= 1e3))
      c.fail("path_following.max_growth", "expected 1..1000");
    p.max_increments = c.get<int>(pf, "path_following.", "max_increments", 0);
    if (p.max_increments < 0 || p.max_increments > 1000000)
      c.fail("path_following.max_increments", "expected 0 (20 x loading.increments) .. 1000000");
    if (p.control != fem::PathControl::none && s.newton.strategy == fem::NewtonStrategy::initial)
      c.fail("path_following", "needs newton.strategy full or modified");
  }
  s.threads = c.get<int>(root, "", "threads", s.threads);
  // The bound of femdem run --threads: each thread is started up front.
  if (s.threads < 0 || s.threads > 1024) c.fail("threads", "expected 0..1024 (0: all cores)");
  s.log_iterations = c.get<bool>(root, "", "log_iterations", false);
  return s;
}
}  // namespace

}  // namespace femdem::couple
