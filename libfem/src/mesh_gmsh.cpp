// Reading .msh / .geo files through the gmsh C++ API.
#include <gmsh.h>

#include <cmath>
#include <fstream>
#include <map>
#include <mutex>

#include "femdem/fem/mesh.hpp"
#include "mesh_topology.hpp"

namespace femdem::fem {

namespace {

// gmsh keeps one global model: serialize every use of it.
std::mutex gmsh_mutex;

// Finalizes gmsh on every exit path, including exceptions.
struct GmshSession {
  GmshSession() {
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ~GmshSession() { gmsh::finalize(); }
};

std::string describe_type(int type) {
  try {
    std::string name;
    int dim, order, n_nodes, n_primary;
    std::vector<double> local;
    gmsh::model::mesh::getElementProperties(type, name, dim, order, n_nodes, local, n_primary);
    return name;
  } catch (...) {
    return "unknown";
  }
}

// The MSH versions whose reading is checked (tests/mesh-formats: the same mesh as ASCII 2.2,
// binary 2.2, ASCII 4.0, ASCII 4.1 and binary 4.1 gives the same results). MSH 1 has no
// physical names, so its groups could only be numbers: refused, as is any other version.
void check_msh_version(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string first, version;
  in >> first >> version;
  if (first == "$NOD" || first == "$PTS")
    throw Error(file.string() +
                ": MSH 1 format, which has no physical group names (expected MSH 4.1 or 2.2: "
                "gmsh -format msh41)");
  if (first != "$MeshFormat")
    throw Error(file.string() +
                ": not a gmsh mesh file (no $MeshFormat header; expected MSH "
                "4.1 or 2.2)");
  if (version != "2.2" && version != "4" && version != "4.0" && version != "4.1")
    throw Error(file.string() + ": MSH version " + version +
                " (expected 4.1, 4.0 or 2.2, ASCII or binary: gmsh -format msh41)");
}

}  // namespace

namespace {
Mesh read_open_model(const std::filesystem::path& file);
}  // namespace

Mesh read_mesh(const std::filesystem::path& file) {
  if (!std::filesystem::exists(file)) throw Error(file.string() + ": no such mesh file");
  if (std::filesystem::is_directory(file))
    throw Error(file.string() + ": is a directory, not a mesh file");
  const std::string ext = file.extension().string();
  if (ext != ".msh" && ext != ".geo")
    throw Error(file.string() + ": mesh files must end in .msh or .geo");

  if (ext == ".msh") check_msh_version(file);

  std::lock_guard<std::mutex> lock(gmsh_mutex);
  GmshSession session;
  // The gmsh API reports errors by throwing the message as a std::string (or an int), which no
  // caller expects: turn every such throw into an Error that names the file.
  try {
    gmsh::open(file.string());
    if (ext == ".geo") {
      gmsh::model::mesh::generate(2);
      // The .geo's Mesh.ElementOrder is honoured by generate(); setOrder makes sure the
      // high-order nodes exist even when the option was set after the geometry.
      double order = 1;
      gmsh::option::getNumber("Mesh.ElementOrder", order);
      if (order > 1) gmsh::model::mesh::setOrder(static_cast<int>(order));
    }
    return read_open_model(file);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(file.string() + ": gmsh could not read or mesh it: " + e.what());
  } catch (const std::string& message) {
    throw Error(file.string() + ": gmsh could not read or mesh it: " + message);
  } catch (...) {
    throw Error(file.string() + ": gmsh could not read or mesh it");
  }
}

namespace {
// The mesh of the model gmsh holds (read from `file`), checked.
Mesh read_open_model(const std::filesystem::path& file) {
  Mesh mesh;
  mesh.source = file.string();

  std::vector<std::size_t> node_tags;
  std::vector<double> coords, param;
  gmsh::model::mesh::getNodes(node_tags, coords, param, -1, -1, false, false);
  std::map<std::size_t, int> index_of_tag;
  for (std::size_t n = 0; n < node_tags.size(); ++n) {
    if (!std::isfinite(coords[3 * n]) || !std::isfinite(coords[3 * n + 1]) ||
        !std::isfinite(coords[3 * n + 2]))
      throw Error(file.string() + ": node " + std::to_string(node_tags[n]) +
                  " has a non-finite coordinate");
    if (std::abs(coords[3 * n + 2]) > 1e-12)
      throw Error(file.string() + ": node " + std::to_string(node_tags[n]) +
                  " has z != 0; only 2D meshes in the x-y plane are supported");
    index_of_tag[node_tags[n]] = static_cast<int>(n);
    mesh.nodes.emplace_back(coords[3 * n], coords[3 * n + 1]);
    mesh.node_ids.push_back(node_tags[n]);
  }
  auto node_index = [&](std::size_t tag) {
    auto it = index_of_tag.find(tag);
    if (it == index_of_tag.end())
      throw Error(file.string() + ": element refers to unknown node " + std::to_string(tag));
    return it->second;
  };

  // All 2D elements, in gmsh order.
  std::map<std::size_t, int> element_of_tag;
  {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> tags, nodes;
    gmsh::model::mesh::getElements(types, tags, nodes, 2, -1);
    for (std::size_t t = 0; t < types.size(); ++t) {
      if (types[t] != 3 && types[t] != 9 && types[t] != 16)
        throw Error(file.string() + ": unsupported element type " + std::to_string(types[t]) +
                    " (" + describe_type(types[t]) +
                    "); supported: Q4 (3), T6 (9), Q8 (16, set Mesh.SecondOrderIncomplete = 1)");
      const auto type = static_cast<ElementType>(types[t]);
      const int nn = node_count(type);
      for (std::size_t e = 0; e < tags[t].size(); ++e) {
        Element el{tags[t][e], type, {}, -1};
        for (int a = 0; a < nn; ++a) el.nodes.push_back(node_index(nodes[t][nn * e + a]));
        element_of_tag[el.id] = static_cast<int>(mesh.elements.size());
        mesh.elements.push_back(std::move(el));
      }
    }
  }
  if (mesh.elements.empty()) throw Error(file.string() + ": the mesh has no 2D elements");

  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  for (const auto& [dim, tag] : groups) {
    PhysicalGroup group;
    group.dim = dim;
    gmsh::model::getPhysicalName(dim, tag, group.name);
    if (group.name.empty()) group.name = "group_" + std::to_string(dim) + "_" + std::to_string(tag);
    if (mesh.group_index(group.name) >= 0)
      throw Error(file.string() + ": physical group name '" + group.name + "' used twice");
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, tag, entities);
    const int group_index = static_cast<int>(mesh.groups.size());
    for (int entity : entities) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> tags, nodes;
      gmsh::model::mesh::getElements(types, tags, nodes, dim, entity);
      for (std::size_t t = 0; t < types.size(); ++t) {
        if (dim == 0) {
          for (auto n : nodes[t]) group.nodes.push_back(node_index(n));
        } else if (dim == 1) {
          if (types[t] != 1 && types[t] != 8)
            throw Error(file.string() + ": group '" + group.name + "' has unsupported line type " +
                        std::to_string(types[t]) + " (" + describe_type(types[t]) + ")");
          const auto lt = static_cast<LineType>(types[t]);
          const int nn = node_count(lt);
          for (std::size_t e = 0; e < tags[t].size(); ++e) {
            BoundaryEdge edge{lt, {}};
            for (int a = 0; a < nn; ++a) edge.nodes.push_back(node_index(nodes[t][nn * e + a]));
            group.edges.push_back(std::move(edge));
          }
        } else if (dim == 2) {
          for (auto etag : tags[t]) {
            const int e = element_of_tag.at(etag);
            if (mesh.elements[e].material_group >= 0)
              throw Error(file.string() + ": element " + std::to_string(etag) +
                          " is in two 2D physical groups ('" +
                          mesh.groups[mesh.elements[e].material_group].name + "' and '" +
                          group.name + "')");
            mesh.elements[e].material_group = group_index;
            group.elements.push_back(e);
          }
        }
      }
    }
    mesh.groups.push_back(std::move(group));
  }

  // Without any 2D group, the whole mesh is one material group "domain".
  bool any_2d = false;
  for (const auto& g : mesh.groups) any_2d = any_2d || g.dim == 2;
  if (!any_2d) {
    PhysicalGroup domain{"domain", 2, {}, {}, {}};
    for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
      mesh.elements[e].material_group = static_cast<int>(mesh.groups.size());
      domain.elements.push_back(static_cast<int>(e));
    }
    mesh.groups.push_back(std::move(domain));
  }
  for (const auto& el : mesh.elements)
    if (el.material_group < 0)
      throw Error(file.string() + ": element " + std::to_string(el.id) +
                  " belongs to no 2D physical group (materials are attached to 2D groups)");

  detail::orient_boundary_edges(mesh);
  detail::collect_group_nodes(mesh);
  check_elements(mesh);
  return mesh;
}
}  // namespace

}  // namespace femdem::fem
