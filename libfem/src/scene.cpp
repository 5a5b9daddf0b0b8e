// Scene YAML parsing with strict validation.
#include "femdem/fem/scene.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "femdem/fem/laws.hpp"
#include "femdem/fem/yaml_check.hpp"

namespace femdem::fem {

namespace {

// Reads one YAML map, remembering which keys were used so that the rest can be refused.
class MapReader {
 public:
  MapReader(const YAML::Node& node, std::string path, const std::string& file)
      : node_(node), path_(std::move(path)), file_(file) {
    if (!node_.IsMap()) fail(path_.empty() ? "(top level)" : path_, "a map of key: value");
  }

  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& got = {}) const {
    std::string msg = file_ + ": key '" + key + "': expected " + expected;
    if (!got.empty()) msg += ", got '" + got + "'";
    throw Error(msg);
  }

  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) {
    used_.insert(k);
    return static_cast<bool>(node_[k]);
  }
  YAML::Node get(const std::string& k) {
    used_.insert(k);
    return node_[k];
  }
  YAML::Node required(const std::string& k, const std::string& expected) {
    if (!has(k)) fail(key(k), expected + " (missing)");
    return get(k);
  }

  double number(const std::string& k, std::optional<double> def, const std::string& expected,
                const std::function<bool(double)>& ok = {}) {
    if (!has(k)) {
      if (!def) fail(key(k), expected + " (missing)");
      return *def;
    }
    const YAML::Node n = get(k);
    double v = 0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(key(k), expected, dump(n));
    // yaml-cpp reads .nan and .inf as numbers: no key of a scene takes them.
    if (!std::isfinite(v)) fail(key(k), "a finite number", dump(n));
    if (ok && !ok(v)) fail(key(k), expected, dump(n));
    return v;
  }
  int integer(const std::string& k, std::optional<int> def, const std::string& expected,
              const std::function<bool(int)>& ok = {}) {
    if (!has(k)) {
      if (!def) fail(key(k), expected + " (missing)");
      return *def;
    }
    const YAML::Node n = get(k);
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) fail(key(k), expected, dump(n));
    if (ok && !ok(v)) fail(key(k), expected, dump(n));
    return v;
  }
  std::string text(const std::string& k, std::optional<std::string> def,
                   const std::vector<std::string>& allowed = {}) {
    std::string expected = "a string";
    if (!allowed.empty()) {
      expected = "one of";
      for (const auto& a : allowed) expected += " " + a;
    }
    if (!has(k)) {
      if (!def) fail(key(k), expected + " (missing)");
      return *def;
    }
    const YAML::Node n = get(k);
    if (!n.IsScalar()) fail(key(k), expected, dump(n));
    const std::string v = n.Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end())
      fail(key(k), expected, v);
    return v;
  }
  bool boolean(const std::string& k, bool def) {
    if (!has(k)) return def;
    const YAML::Node n = get(k);
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key(k), "true or false", dump(n));
    return v;
  }
  void finish() const {
    for (const auto& kv : node_) {
      const std::string k = kv.first.as<std::string>();
      if (!used_.count(k)) {
        std::string known;
        for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
        throw Error(file_ + ": unknown key '" + key(k) + "' (expected one of: " + known + ")");
      }
    }
  }
  static std::string dump(const YAML::Node& n) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }

 private:
  YAML::Node node_;
  std::string path_;
  const std::string& file_;
  std::set<std::string> used_;
};

// The keys each reader knows, declared up front so that finish() can list them even when
// they are absent from the file.
void declare(MapReader& r, std::initializer_list<const char*> keys) {
  for (const char* k : keys) r.has(k);
}

const auto positive = [](double v) { return v > 0; };
// The rectangle's sides: squares of lengths enter the element Jacobians, which must stay finite
// (1e100 leaves room for any unit).
const auto length = [](double v) { return v > 0 && v <= 1e100; };
const auto non_negative = [](double v) { return v >= 0; };
// A stress unit: 1e-100 .. 1e100 keeps the stiffness, the forces and the squares in the
// residual norms within double precision.
const auto stress_unit = [](double v) { return v >= 1e-100 && v <= 1e100; };

// Read again after parse_law validated it.
double young_of(const YAML::Node& law) {
  return law["young"].as<double>();
}

std::shared_ptr<const PointwiseLaw> parse_law(MapReader& r, Kinematics kin, std::string& law) {
  declare(r, {"law", "young", "poisson", "cohesion", "friction", "dilatancy", "softening_modulus",
              "residual_cohesion"});
  law = r.text("law", std::nullopt, {"linear_elastic", "neo_hookean", "drucker_prager"});
  LinearElasticParameters el;
  el.young = r.number("young", std::nullopt,
                      "a number > 0, within [1e-100, 1e100] (Young's modulus)", stress_unit);
  el.poisson = r.number("poisson", std::nullopt, "a number in (-1, 0.5)",
                        [](double v) { return v > -1 && v < 0.5; });
  const auto measure =
      kin == Kinematics::small ? StrainMeasure::linear : StrainMeasure::green_lagrange;
  auto only_dp = [&](const char* k) {
    if (law != "drucker_prager" && r.has(k) && r.get(k))
      r.fail(r.key(k), std::string("no '") + k + "' for law " + law);
  };
  for (const char* k :
       {"cohesion", "friction", "dilatancy", "softening_modulus", "residual_cohesion"})
    only_dp(k);
  if (law == "linear_elastic") return with_strain_measure(make_linear_elastic(el), measure);
  if (law == "neo_hookean") return make_neo_hookean(el);
  DruckerPragerParameters p;
  p.young = el.young;
  p.poisson = el.poisson;
  p.cohesion = r.number("cohesion", std::nullopt, "a number > 0", positive);
  p.friction_deg = r.number("friction", 0.0, "an angle in degrees in [0, 90)",
                            [](double v) { return v >= 0 && v < 90; });
  p.dilatancy_deg = r.number("dilatancy", 0.0, "an angle in degrees in [0, friction]",
                             [&](double v) { return v >= 0 && v <= p.friction_deg; });
  p.softening_modulus = r.number("softening_modulus", 0.0, "a number (dc/dk, < 0 softens)");
  p.residual_cohesion = r.number("residual_cohesion", 0.0, "a number in [0, cohesion]",
                                 [&](double v) { return v >= 0 && v <= p.cohesion; });
  try {
    return with_strain_measure(make_drucker_prager(p), measure);
  } catch (const Error& e) {
    r.fail(r.key("softening_modulus"), e.what());
  }
}

ImposedComponent parse_component(MapReader& parent, const std::string& k, const std::string& file) {
  ImposedComponent c;
  if (!parent.has(k)) return c;
  c.active = true;
  const YAML::Node n = parent.get(k);
  const std::string expected = "a number (increment over the stage) or {total: x, rate: v}";
  if (n.IsScalar()) {
    if (!YAML::convert<double>::decode(n, c.total))
      parent.fail(parent.key(k), expected, MapReader::dump(n));
    if (!std::isfinite(c.total)) parent.fail(parent.key(k), "a finite number", MapReader::dump(n));
    return c;
  }
  if (!n.IsMap()) parent.fail(parent.key(k), expected, MapReader::dump(n));
  MapReader r(n, parent.key(k), file);
  declare(r, {"total", "rate"});
  c.total = r.number("total", 0.0, "a number");
  c.rate = r.number("rate", 0.0, "a number (displacement per unit time)");
  r.finish();
  return c;
}

YAML::Node sequence(MapReader& r, const std::string& k) {
  if (!r.has(k)) return YAML::Node(YAML::NodeType::Sequence);
  YAML::Node n = r.get(k);
  if (!n.IsSequence()) r.fail(r.key(k), "a list", MapReader::dump(n));
  return n;
}

Stage parse_stage(const YAML::Node& node, const std::string& path, const std::string& file) {
  MapReader r(node, path, file);
  declare(r, {"name", "duration", "increments", "displacements", "pressures", "tractions",
              "body_forces", "node_fields", "path_following"});
  Stage s;
  s.name = r.text("name", path);
  s.duration = r.number("duration", 1.0, "a number > 0", positive);
  s.increments = r.integer("increments", 1, "an integer >= 1", [](int v) { return v >= 1; });
  const auto disp = sequence(r, "displacements");
  for (std::size_t i = 0; i < disp.size(); ++i) {
    MapReader d(disp[i], path + ".displacements[" + std::to_string(i) + "]", file);
    declare(d, {"group", "ux", "uy"});
    ImposedDisplacement id;
    id.group = d.text("group", std::nullopt);
    id.component[0] = parse_component(d, "ux", file);
    id.component[1] = parse_component(d, "uy", file);
    if (!id.component[0].active && !id.component[1].active) d.fail(d.key("ux"), "ux and/or uy");
    d.finish();
    s.displacements.push_back(id);
  }
  const auto pres = sequence(r, "pressures");
  for (std::size_t i = 0; i < pres.size(); ++i) {
    MapReader d(pres[i], path + ".pressures[" + std::to_string(i) + "]", file);
    declare(d, {"group", "value", "start"});
    PressureLoad p;
    p.group = d.text("group", std::nullopt);
    p.end = d.number("value", std::nullopt,
                     "a number (pressure at the end of the stage, compression > 0)");
    p.start = d.number("start", p.end, "a number (pressure at the start of the stage)");
    d.finish();
    s.pressures.push_back(p);
  }
  const auto trac = sequence(r, "tractions");
  for (std::size_t i = 0; i < trac.size(); ++i) {
    MapReader d(trac[i], path + ".tractions[" + std::to_string(i) + "]", file);
    declare(d, {"group", "tx", "ty", "start_tx", "start_ty"});
    TractionLoad t;
    t.group = d.text("group", std::nullopt);
    t.end = Vec2(d.number("tx", 0.0, "a number (traction per reference length)"),
                 d.number("ty", 0.0, "a number (traction per reference length)"));
    t.start = Vec2(d.number("start_tx", t.end(0), "a number"),
                   d.number("start_ty", t.end(1), "a number"));
    d.finish();
    s.tractions.push_back(t);
  }
  const auto body = sequence(r, "body_forces");
  for (std::size_t i = 0; i < body.size(); ++i) {
    MapReader d(body[i], path + ".body_forces[" + std::to_string(i) + "]", file);
    declare(d, {"group", "bx", "by"});
    BodyForce b;
    b.group = d.text("group", std::string());
    b.value = Vec2(d.number("bx", 0.0, "a number"), d.number("by", 0.0, "a number"));
    d.finish();
    s.body_forces.push_back(b);
  }
  // Conditions on the node field of an element formulation (e.g. v_ij of the second-gradient
  // element, component 2 i + j); the solver checks the component against the formulation.
  const auto fields = sequence(r, "node_fields");
  for (std::size_t i = 0; i < fields.size(); ++i) {
    MapReader d(fields[i], path + ".node_fields[" + std::to_string(i) + "]", file);
    declare(d, {"group", "component", "total"});
    ImposedNodeField f;
    f.group = d.text("group", std::nullopt);
    f.component =
        d.integer("component", std::nullopt, "an integer >= 0 (index of the node-field component)",
                  [](int v) { return v >= 0; });
    f.total = d.number("total", 0.0, "a number (change of the value over the stage)");
    d.finish();
    s.node_fields.push_back(f);
  }
  // Path following (docs/fem-scene.md): {control: displacement, terms: [{group, component,
  // weight}], increment, max_growth, max_increments} or {control: arc_length, ...}.
  if (r.has("path_following") && r.get("path_following")) {
    MapReader d(r.get("path_following"), path + ".path_following", file);
    declare(d, {"control", "terms", "increment", "max_growth", "max_increments"});
    PathFollowing& pf = s.path_following;
    pf.control = path_control_from_string(
        d.text("control", std::nullopt, {"none", "displacement", "arc_length"}));
    const auto terms = sequence(d, "terms");
    for (std::size_t i = 0; i < terms.size(); ++i) {
      MapReader t(terms[i], path + ".path_following.terms[" + std::to_string(i) + "]", file);
      declare(t, {"group", "component", "weight"});
      ControlTerm term;
      term.group = t.text("group", std::nullopt);
      term.component = t.text("component", std::nullopt, {"x", "y"}) == "x" ? 0 : 1;
      term.weight = t.number("weight", 1.0, "a number (the term's factor)");
      t.finish();
      pf.terms.push_back(term);
    }
    if (pf.control == PathControl::displacement && pf.terms.empty())
      d.fail(d.key("terms"), "a non-empty list of {group, component: x or y, weight}");
    if (pf.control != PathControl::displacement && !pf.terms.empty())
      d.fail(d.key("terms"), "no terms for control " + to_string(pf.control));
    pf.increment =
        d.number("increment", 0.0, "a number >= 0 (0: from the first increment)", non_negative);
    pf.max_growth = d.number("max_growth", 1.0, "a number in [1, 1000]",
                             [](double v) { return v >= 1 && v <= 1000; });
    pf.max_increments =
        d.integer("max_increments", 0, "an integer in [0, 1000000] (0: 20 x increments)",
                  [](int v) { return v >= 0 && v <= 1000000; });
    d.finish();
  }
  r.finish();
  return s;
}

}  // namespace

std::vector<std::string> Scene::loaded_groups() const {
  std::vector<std::string> g;
  auto add = [&](const std::string& n) {
    if (std::find(g.begin(), g.end(), n) == g.end()) g.push_back(n);
  };
  for (const auto& s : stages) {
    for (const auto& d : s.displacements) add(d.group);
    for (const auto& p : s.pressures) add(p.group);
    for (const auto& t : s.tractions) add(t.group);
  }
  return g;
}

Mesh Scene::build_mesh() const {
  Mesh mesh = mesh_file ? read_mesh(*mesh_file) : make_rectangle_mesh(rectangle);
  // Every group the scene names must exist, reported with both file names.
  auto need = [&](const std::string& g, const char* what) {
    if (mesh.group_index(g) < 0)
      throw Error(file.string() + ": " + what + " group '" + g + "' is not a physical group of " +
                  mesh.source);
  };
  for (const auto& m : materials) need(m.group, "material");
  for (const auto& g : loaded_groups()) need(g, "boundary-condition");
  for (const auto& s : stages)
    for (const auto& f : s.node_fields) need(f.group, "node-field");
  return mesh;
}

std::vector<MaterialAssignment> Scene::make_materials() const {
  return make_materials(false);
}

std::vector<MaterialAssignment> Scene::make_materials(bool regularization_provided) const {
  if (regularization.enabled() && !regularization_provided)
    throw Error(file.string() + ": key 'regularization': " + regularization.type +
                " is provided by libcouple; this tool runs only the classical model (use sg-run)");
  std::vector<MaterialAssignment> a;
  for (const auto& m : materials)
    a.push_back({m.group, std::make_shared<PointwiseMaterial>(
                              std::const_pointer_cast<PointwiseLaw>(m.pointwise))});
  return a;
}

namespace {
Scene parse_scene(const YAML::Node& root, const std::filesystem::path& path);
}  // namespace

Scene load_scene(const std::filesystem::path& path) {
  const std::string file = path.string();
  // A directory opens as a stream whose first read throws a stream error, not a YAML one.
  if (std::filesystem::is_directory(path)) throw Error(file + ": is a directory, not a scene file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error(file + ": cannot open the scene file");
  } catch (const YAML::Exception& e) {
    throw Error(file + ": YAML syntax error: " + e.what());
  } catch (const std::exception& e) {
    throw Error(file + ": cannot read the scene file: " + e.what());
  }
  check_yaml_file(file);
  if (!root || root.IsNull()) throw Error(file + ": the scene file is empty");
  try {
    return parse_scene(root, path);
  } catch (const YAML::Exception& e) {
    // A conversion the checks did not foresee (a non-scalar key, ...): still name the file.
    throw Error(file + ": " + e.what());
  }
}

namespace {
Scene parse_scene(const YAML::Node& root, const std::filesystem::path& path) {
  Scene scene;
  scene.file = path;
  const std::string file = path.string();
  MapReader r(root, "", file);
  declare(r, {"mesh", "kinematics", "materials", "solver", "stages", "output", "regularization"});

  {
    MapReader m(r.required("mesh", "a map with 'file' or 'rectangle'"), "mesh", file);
    declare(m, {"file", "rectangle"});
    if (m.has("file") == m.has("rectangle"))
      m.fail("mesh", "exactly one of 'file' and 'rectangle'");
    if (m.has("file")) {
      std::filesystem::path p = m.text("file", std::nullopt);
      if (p.is_relative()) p = path.parent_path() / p;
      scene.mesh_file = p;
    } else {
      MapReader q(m.get("rectangle"), "mesh.rectangle", file);
      declare(q, {"width", "height", "nx", "ny", "element", "weak_cells"});
      auto& s = scene.rectangle;
      s.width = q.number("width", std::nullopt, "a number in (0, 1e100]", length);
      s.height = q.number("height", std::nullopt, "a number in (0, 1e100]", length);
      s.nx = q.integer("nx", std::nullopt, "an integer >= 1", [](int v) { return v >= 1; });
      s.ny = q.integer("ny", std::nullopt, "an integer >= 1", [](int v) { return v >= 1; });
      s.type = element_type_from_string(q.text("element", "Q8", {"Q4", "Q8", "T6"}));
      const auto weak = sequence(q, "weak_cells");
      for (std::size_t i = 0; i < weak.size(); ++i) {
        const auto& c = weak[i];
        std::array<int, 2> ij{};
        if (!c.IsSequence() || c.size() != 2 || !YAML::convert<int>::decode(c[0], ij[0]) ||
            !YAML::convert<int>::decode(c[1], ij[1]) || ij[0] < 0 || ij[0] >= s.nx || ij[1] < 0 ||
            ij[1] >= s.ny)
          q.fail("mesh.rectangle.weak_cells[" + std::to_string(i) + "]",
                 "[i, j] with 0 <= i < nx, 0 <= j < ny", MapReader::dump(c));
        s.weak_cells.push_back(ij);
      }
      q.finish();
    }
    m.finish();
  }
  scene.kinematics = r.text("kinematics", "large", {"small", "large"}) == "small"
                         ? Kinematics::small
                         : Kinematics::large;
  {
    const YAML::Node mats = r.required("materials", "a map group: {law: ...}");
    if (!mats.IsMap() || mats.size() == 0) r.fail("materials", "a non-empty map group: {law: ...}");
    for (const auto& kv : mats) {
      const std::string group = kv.first.as<std::string>();
      MapReader lr(kv.second, "materials." + group, file);
      SceneMaterial sm;
      sm.group = group;
      sm.pointwise = parse_law(lr, scene.kinematics, sm.law);
      lr.finish();
      scene.materials.push_back(sm);
      // The stress unit of the absolute tolerance: the stiffest material's modulus.
      scene.newton.stress_scale = std::max(scene.newton.stress_scale, young_of(kv.second));
    }
  }
  if (r.has("solver")) {
    MapReader s(r.get("solver"), "solver", file);
    declare(s, {"strategy", "residual_tolerance", "absolute_tolerance", "energy_tolerance",
                "max_iterations", "line_search", "cut_factor", "grow_factor", "easy_iterations",
                "min_step_fraction", "anderson_depth", "line_search_floor"});
    auto& n = scene.newton;
    n.strategy =
        newton_strategy_from_string(s.text("strategy", "full", {"full", "modified", "initial"}));
    n.residual_tolerance =
        s.number("residual_tolerance", n.residual_tolerance, "a number > 0", positive);
    n.absolute_tolerance = s.number(
        "absolute_tolerance", n.absolute_tolerance,
        "a number >= 0 (in units of the largest Young's modulus x the mesh's size)", non_negative);
    n.energy_tolerance =
        s.number("energy_tolerance", n.energy_tolerance, "a number >= 0", non_negative);
    n.max_iterations = s.integer("max_iterations", n.max_iterations, "an integer >= 1",
                                 [](int v) { return v >= 1; });
    n.line_search = s.boolean("line_search", n.line_search);
    n.cut_factor = s.number("cut_factor", n.cut_factor, "a number in (0, 1)",
                            [](double v) { return v > 0 && v < 1; });
    n.grow_factor =
        s.number("grow_factor", n.grow_factor, "a number >= 1", [](double v) { return v >= 1; });
    n.easy_iterations = s.integer("easy_iterations", n.easy_iterations, "an integer >= 0",
                                  [](int v) { return v >= 0; });
    n.min_step_fraction = s.number("min_step_fraction", n.min_step_fraction, "a number in (0, 1]",
                                   [](double v) { return v > 0 && v <= 1; });
    n.line_search_floor =
        s.number("line_search_floor", n.line_search_floor, "a number >= 0", non_negative);
    n.anderson_depth = s.integer("anderson_depth", n.anderson_depth, "an integer 0 (off) .. 20",
                                 [](int v) { return v >= 0 && v <= 20; });
    s.finish();
  }
  {
    const YAML::Node st = r.required("stages", "a list of stages");
    if (!st.IsSequence() || st.size() == 0)
      r.fail("stages", "a non-empty list of stages", MapReader::dump(st));
    for (std::size_t i = 0; i < st.size(); ++i)
      scene.stages.push_back(parse_stage(st[i], "stages[" + std::to_string(i) + "]", file));
  }
  if (r.has("regularization")) {
    const YAML::Node n = r.get("regularization");
    const std::string expected = "none or {type: second_gradient, D: a number > 0}";
    if (n.IsScalar()) {
      if (n.Scalar() != "none") r.fail("regularization", expected, n.Scalar());
    } else {
      if (!n.IsMap()) r.fail("regularization", expected, MapReader::dump(n));
      MapReader g(n, "regularization", file);
      declare(g, {"type", "D"});
      scene.regularization.type = g.text("type", std::nullopt, {"none", "second_gradient"});
      if (scene.regularization.type == "second_gradient")
        scene.regularization.D = g.number(
            "D", std::nullopt, "a number > 0 (second-gradient modulus, force units)", positive);
      else if (g.has("D") && g.get("D"))
        g.fail("regularization.D", "no D with type none");
      g.finish();
    }
  }
  if (r.has("output")) {
    MapReader o(r.get("output"), "output", file);
    declare(o, {"every", "log_iterations"});
    scene.output_every = o.integer("every", 1, "an integer >= 1", [](int v) { return v >= 1; });
    scene.log_iterations = o.boolean("log_iterations", false);
    o.finish();
  }
  r.finish();
  return scene;
}
}  // namespace

}  // namespace femdem::fem
