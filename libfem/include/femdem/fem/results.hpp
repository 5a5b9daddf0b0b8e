#pragma once
// Results of a run: results.h5 (HDF5), results.xdmf (XDMF 3 time series for ParaView) and
// history.csv. Written so that a run killed at any moment leaves readable files: while it runs,
// each increment's fields are one file increments/NNNNNN.h5 (temporary name, fsync, rename) and
// the XDMF (rewritten the same way after each increment) references only complete files; at the
// end they are gathered into results.h5. A restart continues the series (docs/restart.md).
// Every write is checked (atomic_file.hpp): a full disk throws Error naming the file and the
// cause, and leaves the files already there complete.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "femdem/fem/atomic_file.hpp"  // write_text_atomically, sync_file (the writes below)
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

/// The header and the complete rows of a CSV whose first column is an increment number, up to
/// last_increment (an unterminated last line, i.e. half written, is dropped).
std::string csv_rows_up_to(const std::string& text, int last_increment);

/// results.h5 root attributes `format` and `version` (docs/formats.md).
inline constexpr const char* kResultsFormat = "femdem-fem-results";
inline constexpr int kResultsVersion = 1;

class ResultsWriter {
 public:
  /// Creates `folder` and starts the series. `history_groups` get the columns
  /// <group>_fx, <group>_fy, <group>_ux, <group>_uy. resume_after >= 0: a restart from that
  /// increment — the increments and history rows written up to it are kept, later ones dropped.
  ResultsWriter(const std::filesystem::path& folder, const StaticSolver& solver,
                std::vector<std::string> history_groups, int resume_after = -1);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  /// Appends a line to history.csv; with `fields`, also the nodal and Gauss-point fields.
  void write_increment(const StaticSolver& solver, const IncrementReport& report, bool fields);
  /// Gathers the increments into results.h5 and points the XDMF file to it.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace femdem::fem
