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

/// The `regularization` key. libfem only reads it: the formulation it names lives in
/// libcouple (couple::make_regularization), which the tool running the scene links.
struct Regularization {
  std::string type = "none";  ///< none or second_gradient
  double D = 0.0;             ///< second_gradient: the modulus of Sigma_ijk = D dv_ij/dx_k
  bool enabled() const { return type != "none"; }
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
  Regularization regularization;

  /// Groups that carry a boundary condition in some stage, in order of first appearance.
  std::vector<std::string> loaded_groups() const;
  Mesh build_mesh() const;
  /// Throws Error when the scene asks for a regularization: a caller that cannot provide the
  /// formulation must not silently run the classical model instead.
  std::vector<MaterialAssignment> make_materials() const;
  /// For callers that build the regularization's formulation themselves.
  std::vector<MaterialAssignment> make_materials(bool regularization_provided) const;
};

/// Parses and validates a scene: unknown keys, wrong types and out-of-range values throw
/// Error naming the file, the key and the expected form. Relative mesh paths are resolved
/// against the scene's folder.
Scene load_scene(const std::filesystem::path& file);

}  // namespace femdem::fem
