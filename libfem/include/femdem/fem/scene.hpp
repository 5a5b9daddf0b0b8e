#pragma once
// The scene file (YAML) of fem-run: mesh, kinematics, materials, solver options, stages.
// The format is documented in docs/fem-scene.md.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "femdem/fem/material.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/solver.hpp"

namespace femdem::fem {

struct SceneMaterial {
  std::string group;
  std::string law;  ///< linear_elastic, neo_hookean, drucker_prager
  std::shared_ptr<const PointwiseLaw> pointwise;
};

struct Scene {
  std::filesystem::path file;
  std::optional<std::filesystem::path> mesh_file;  ///< or a rectangle
  RectangleSpec rectangle;
  Kinematics kinematics = Kinematics::large;
  std::vector<SceneMaterial> materials;
  NewtonOptions newton;
  bool log_iterations = false;
  int output_every = 1;
  std::vector<Stage> stages;

  /// Groups that carry a boundary condition in some stage, in order of first appearance.
  std::vector<std::string> loaded_groups() const;
  Mesh build_mesh() const;
  std::vector<MaterialAssignment> make_materials() const;
};

/// Parses and validates a scene: unknown keys, wrong types and out-of-range values throw
/// Error naming the file, the key and the expected form. Relative mesh paths are resolved
/// against the scene's folder.
Scene load_scene(const std::filesystem::path& file);

}  // namespace femdem::fem
