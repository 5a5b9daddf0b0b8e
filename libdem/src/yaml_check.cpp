#include "femdem/dem/yaml_check.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "femdem/dem/error.hpp"

namespace femdem::dem {

namespace {

// Walks maps and sequences; `path` is the dotted key of `node` ("" at the top).
void check_node(const YAML::Node& node, const std::string& path, const std::string& origin) {
  if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i)
      check_node(node[i], path + "[" + std::to_string(i) + "]", origin);
    return;
  }
  if (!node.IsMap()) return;
  std::map<std::string, int> first_line;
  for (const auto& kv : node) {
    // A non-scalar key (`[a]: 1`) has no name to compare: the readers refuse it anyway.
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : YAML::Dump(kv.first);
    const std::string full = path.empty() ? key : path + "." + key;
    const int line = kv.first.Mark().line + 1;
    const auto [it, fresh] = first_line.emplace(key, line);
    if (!fresh)
      throw DemError(origin + ":" + std::to_string(line) + ": key '" + full +
                     "' given twice (first at line " + std::to_string(it->second) + ")");
    check_node(kv.second, full, origin);
  }
}

}  // namespace

void check_yaml_text(const std::string& text, const std::string& origin) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception&) {
    return;
  }
  if (documents.size() > 1)
    throw DemError(origin + ": " + std::to_string(documents.size()) +
                   " YAML documents, expected one");
  if (!documents.empty()) check_node(documents.front(), "", origin);
}

void check_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) return;
  std::stringstream text;
  text << in.rdbuf();
  if (in.bad()) return;
  check_yaml_text(text.str(), path);
}

}  // namespace femdem::dem
