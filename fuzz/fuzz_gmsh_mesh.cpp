// Fuzz target: the gmsh mesh reader (.msh -> fem::Mesh, then the element checks).
// Structure-aware: the input bytes choose the content of a syntactically valid MSH 2.2 file
// (node coordinates including NaN, huge and duplicate values; physical groups that may be
// missing, misnamed or of the wrong dimension; element types including unsupported ones; node
// references that may be invalid; inverted or degenerate elements). What is under test is
// femdem's validation of what gmsh parsed, not gmsh's own byte-level parser.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>

#include "femdem/fem/mesh.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  std::ostringstream msh;
  msh << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  const char* names[] = {"domain", "bottom", "top", "left", "right", "corner", "weak", "x y"};
  const int n_groups = in.ConsumeIntegralInRange(0, 8);
  msh << "$PhysicalNames\n" << n_groups << "\n";
  for (int g = 0; g < n_groups; ++g)
    msh << in.ConsumeIntegralInRange(0, 3) << " " << g + 1 << " \""
        << names[in.ConsumeIntegralInRange(0, 7)] << "\"\n";
  msh << "$EndPhysicalNames\n";
  const int n_nodes = in.ConsumeIntegralInRange(1, 40);
  const double special[] = {0.0,
                            1.0,
                            -1.0,
                            0.5,
                            1e300,
                            -1e300,
                            1e-300,
                            std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity()};
  msh << "$Nodes\n" << n_nodes << "\n";
  msh.precision(17);
  for (int i = 1; i <= n_nodes; ++i) {
    double xy[2];
    for (double& v : xy)
      v = in.ConsumeBool() ? special[in.ConsumeIntegralInRange(0, 8)]
                           : in.ConsumeFloatingPointInRange(-2.0, 2.0);
    msh << i << " " << xy[0] << " " << xy[1] << " 0\n";
  }
  msh << "$EndNodes\n";
  // gmsh element types: 1 line2, 2 tri3, 3 quad4, 8 line3, 9 tri6, 15 point, 16 quad8, 10 quad9.
  const int types[] = {1, 2, 3, 8, 9, 15, 16, 10};
  const int nodes_of[] = {2, 3, 4, 3, 6, 1, 8, 9};
  const int n_elements = in.ConsumeIntegralInRange(1, 30);
  msh << "$Elements\n" << n_elements << "\n";
  for (int e = 1; e <= n_elements; ++e) {
    const int t = in.ConsumeIntegralInRange(0, 7);
    msh << e << " " << types[t] << " 2 " << in.ConsumeIntegralInRange(0, n_groups + 1) << " "
        << in.ConsumeIntegralInRange(1, 4);
    for (int k = 0; k < nodes_of[t]; ++k) msh << " " << in.ConsumeIntegralInRange(1, n_nodes);
    msh << "\n";
  }
  msh << "$EndElements\n";
  const std::string text = msh.str();
  const auto path = femdem::fuzz::write_input(
      "mesh.msh", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  try {
    const femdem::fem::Mesh mesh = femdem::fem::read_mesh(path);
    femdem::fem::check_elements(mesh);
    // Accepted meshes have finite coordinates and valid node references.
    for (const auto& node : mesh.nodes)
      if (!node.allFinite()) std::abort();
    for (const auto& element : mesh.elements)
      for (int n : element.nodes)
        if (n < 0 || static_cast<std::size_t>(n) >= mesh.nodes.size()) std::abort();
  } catch (const std::exception& e) {
    femdem::fuzz::require_message(e);
  }
  return 0;
}
