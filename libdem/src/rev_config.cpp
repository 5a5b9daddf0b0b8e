#include "femdem/dem/rev_config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "femdem/dem/error.hpp"
#include "femdem/dem/yaml_check.hpp"

namespace femdem::dem {

namespace {

[[noreturn]] void fail(const std::string& origin, const std::string& key, const std::string& what) {
  throw DemError(origin + ": key '" + key + "': " + what);
}

template <typename T>
T read_scalar(const YAML::Node& node, const std::string& origin, const std::string& key,
              const char* expected) {
  if (!node.IsScalar()) fail(origin, key, std::string("expected ") + expected);
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(origin, key, std::string("expected ") + expected + ", got '" + node.Scalar() + "'");
  }
}

double read_double(const YAML::Node& node, const std::string& origin, const std::string& key) {
  const double value = read_scalar<double>(node, origin, key, "a number");
  if (!std::isfinite(value)) fail(origin, key, "expected a finite number");
  return value;
}

using Setter = std::function<void(const YAML::Node&, const std::string&)>;

void apply_map(const YAML::Node& node, const std::string& origin, const std::string& prefix,
               const std::map<std::string, Setter>& setters) {
  if (!node.IsMap()) fail(origin, prefix.empty() ? "(top level)" : prefix, "expected a mapping");
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const std::string full = prefix.empty() ? key : prefix + "." + key;
    auto it = setters.find(key);
    if (it == setters.end()) {
      std::string known;
      for (const auto& [name, setter] : setters) known += (known.empty() ? "" : ", ") + name;
      fail(origin, full, "unknown key (known keys: " + known + ")");
    }
    it->second(entry.second, full);
  }
}

}  // namespace

RevConfig parse_rev_config(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw DemError(origin + ": not valid YAML: " + e.what());
  }
  check_yaml_text(yaml_text, origin);
  RevConfig config;
  if (!root || root.IsNull()) return config;
  auto number = [&](double& target) {
    return [&](const YAML::Node& n, const std::string& k) { target = read_double(n, origin, k); };
  };
  PreparationConfig& prep = config.preparation;
  std::map<std::string, Setter> prep_setters{
      {"initial_packing_fraction", number(prep.initial_packing_fraction)},
      {"inertial_number", number(prep.inertial_number)},
      {"stress_tolerance", number(prep.stress_tolerance)},
      {"unbalanced_force_tolerance", number(prep.unbalanced_force_tolerance)},
      {"kinetic_tolerance", number(prep.kinetic_tolerance)},
      {"servo_periods", number(prep.servo_periods)},
      {"max_steps",
       [&](const YAML::Node& n, const std::string& k) {
         prep.max_steps = read_scalar<std::uint64_t>(n, origin, k, "a positive integer");
       }},
  };
  std::map<std::string, Setter> setters{
      {"n_grains",
       [&](const YAML::Node& n, const std::string& k) {
         config.n_grains = read_scalar<int>(n, origin, k, "an integer");
       }},
      {"seed",
       [&](const YAML::Node& n, const std::string& k) {
         config.seed = read_scalar<std::uint64_t>(n, origin, k, "a non-negative integer");
       }},
      {"kappa", number(config.kappa)},
      {"p_star", number(config.p_star)},
      {"mu", number(config.mu)},
      {"kt_over_kn", number(config.kt_over_kn)},
      {"d_min_over_d_max", number(config.d_min_over_d_max)},
      {"damping_ratio", number(config.damping_ratio)},
      {"dt_fraction", number(config.dt_fraction)},
      {"skin", number(config.skin)},
      {"preparation",
       [&](const YAML::Node& n, const std::string& k) { apply_map(n, origin, k, prep_setters); }},
  };
  try {
    apply_map(root, origin, "", setters);
  } catch (const YAML::Exception& e) {
    // A conversion the checks did not foresee (a non-scalar key, ...): still name the file.
    throw DemError(origin + ": " + e.what());
  }
  validate(config, origin);
  return config;
}

void validate(const RevConfig& c, const std::string& origin) {
  auto require = [&](bool ok, const char* key, const char* expected) {
    if (!ok) fail(origin, key, std::string("expected ") + expected);
  };
  require(c.n_grains >= 2 && c.n_grains <= 1000000, "n_grains", "an integer in [2, 1e6]");
  require(c.kappa > 0.0, "kappa", "kappa > 0 (kn / sigma2)");
  // dt = dt_fraction sqrt(m_min / max(kn, 3 kt)): an infinite stiffness gives dt = 0.
  require(std::isfinite(c.kappa * std::max(1.0, 3.0 * c.kt_over_kn)), "kappa",
          "kappa and kappa * 3 kt_over_kn finite (the time step follows the stiffness)");
  // 1e6: a million times the confinement, far past any cemented soil (the paper's 0..10), and
  // small enough that the cohesive forces and energies stay within double precision.
  require(c.p_star >= 0.0 && c.p_star <= 1e6, "p_star", "p_star in [0, 1e6]");
  require(c.mu >= 0.0, "mu", "mu >= 0");
  require(c.kt_over_kn >= 0.0, "kt_over_kn", "kt_over_kn >= 0");
  require(c.d_min_over_d_max > 0.0 && c.d_min_over_d_max <= 1.0, "d_min_over_d_max",
          "a ratio in (0, 1]");
  require(c.damping_ratio >= 0.0 && c.damping_ratio < 1.0, "damping_ratio",
          "a fraction of critical damping in [0, 1)");
  require(c.dt_fraction > 0.0 && c.dt_fraction <= 0.5, "dt_fraction",
          "a value in (0, 0.5] (stability of the explicit scheme)");
  require(c.skin > 0.0 && c.skin <= 2.0, "skin", "a value in (0, 2] mean diameters");
  const PreparationConfig& p = c.preparation;
  require(p.initial_packing_fraction > 0.05 && p.initial_packing_fraction <= 0.6,
          "preparation.initial_packing_fraction", "a value in (0.05, 0.6]");
  require(p.inertial_number > 0.0 && p.inertial_number <= 0.1, "preparation.inertial_number",
          "a value in (0, 0.1]");
  require(p.stress_tolerance > 0.0 && p.stress_tolerance < 0.5, "preparation.stress_tolerance",
          "a value in (0, 0.5)");
  require(p.unbalanced_force_tolerance > 0.0, "preparation.unbalanced_force_tolerance",
          "a positive value");
  require(p.kinetic_tolerance > 0.0, "preparation.kinetic_tolerance", "a positive value");
  require(p.max_steps > 0, "preparation.max_steps", "a positive integer");
  require(p.servo_periods >= 0.01 && p.servo_periods <= 100.0, "preparation.servo_periods",
          "a value in [0.01, 100]");
}

RevConfig load_rev_config(const std::string& path) {
  // A directory opens as a stream that reads nothing: it would pass for an empty file.
  if (std::filesystem::is_directory(path))
    throw DemError(path + ": is a directory, not an REV configuration file");
  std::ifstream in(path);
  if (!in) throw DemError(path + ": cannot open the REV configuration file");
  std::stringstream text;
  text << in.rdbuf();
  // An empty file is more likely a failed write than a wish for the defaults (which are what
  // dem-pack gives without --config): refuse it rather than prepare the 400-grain paper REV.
  if (text.str().find_first_not_of(" \t\r\n") == std::string::npos)
    throw DemError(path +
                   ": the REV configuration file is empty (leave out --config for the "
                   "defaults)");
  return parse_rev_config(text.str(), path);
}

std::string to_yaml(const RevConfig& c) {
  std::ostringstream out;
  out.precision(17);
  out << "n_grains: " << c.n_grains << "\nseed: " << c.seed << "\nkappa: " << c.kappa
      << "\np_star: " << c.p_star << "\nmu: " << c.mu << "\nkt_over_kn: " << c.kt_over_kn
      << "\nd_min_over_d_max: " << c.d_min_over_d_max << "\ndamping_ratio: " << c.damping_ratio
      << "\ndt_fraction: " << c.dt_fraction << "\nskin: " << c.skin << "\npreparation:\n"
      << "  initial_packing_fraction: " << c.preparation.initial_packing_fraction
      << "\n  inertial_number: " << c.preparation.inertial_number
      << "\n  stress_tolerance: " << c.preparation.stress_tolerance
      << "\n  unbalanced_force_tolerance: " << c.preparation.unbalanced_force_tolerance
      << "\n  kinetic_tolerance: " << c.preparation.kinetic_tolerance
      << "\n  max_steps: " << c.preparation.max_steps
      << "\n  servo_periods: " << c.preparation.servo_periods << "\n";
  return out.str();
}

}  // namespace femdem::dem
