#pragma once
// Results of a run: results.h5 (HDF5), results.xdmf (XDMF 3 time series for ParaView) and
// history.csv, each written under a temporary name and renamed when complete.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "femdem/fem/solver.hpp"

namespace femdem::fem {

/// Strain invariants at a Gauss point. The strain is Green-Lagrange E = (F^T F - I)/2 in
/// large-strain mode and sym(F - I) in small-strain mode, with E33 = 0 (plane strain):
/// volumetric = tr E, deviator_J2 = e:e/2 with e = E - tr(E)/3 I (3D deviator).
struct StrainInvariants {
  double volumetric = 0.0, deviator_J2 = 0.0;
};
StrainInvariants strain_invariants(const Mat2& F, Kinematics kinematics);

/// Cauchy stress (in-plane) from P: P F^T / J in large strain, sym(P) in small strain.
Mat2 cauchy_stress(const Mat2& F, const Mat2& P, Kinematics kinematics);

class ResultsWriter {
 public:
  /// Creates `folder` and opens the temporary files. `history_groups` get the columns
  /// <group>_fx, <group>_fy, <group>_ux, <group>_uy.
  ResultsWriter(const std::filesystem::path& folder, const StaticSolver& solver,
                std::vector<std::string> history_groups);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// Appends a line to history.csv; with `fields`, also the nodal and Gauss-point fields.
  void write_increment(const StaticSolver& solver, const IncrementReport& report, bool fields);
  /// Writes the XDMF file and renames every file to its final name.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace femdem::fem
