#include "femdem/dem/yaml_check.hpp"

#include <yaml-cpp/eventhandler.h>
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

// Where each document starts, from yaml-cpp's event stream (nothing is built).
struct DocumentStarts : YAML::EventHandler {
  std::vector<std::size_t> positions;
  void OnDocumentStart(const YAML::Mark& mark) override { positions.push_back(mark.pos); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The number of documents in `text`, or kNoProgress where yaml-cpp makes none: on some invalid
// input (",\x01", found by fuzzing) it reports a new document at the same place forever (so
// YAML::LoadAll never returns), while YAML::Load reads it as an empty document.
constexpr std::size_t kNoProgress = static_cast<std::size_t>(-1);
std::size_t document_count(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts starts;
  while (parser.HandleNextDocument(starts)) {
    const auto& p = starts.positions;
    if (p.size() >= 2 && p[p.size() - 1] <= p[p.size() - 2]) return kNoProgress;
  }
  return starts.positions.size();
}

}  // namespace

void check_yaml_text(const std::string& text, const std::string& origin) {
  YAML::Node document;
  std::size_t documents = 0;
  try {
    documents = document_count(text);
    if (documents == 1) document = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return;
  }
  if (documents == kNoProgress)
    throw DemError(origin + ": not valid YAML (yaml-cpp reads no document from it)");
  if (documents > 1)
    throw DemError(origin + ": " + std::to_string(documents) + " YAML documents, expected one");
  if (documents == 1) check_node(document, "", origin);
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
