// fem-bench: wall-clock cost of one Newton iteration (assembly, symbolic analysis, numeric
// factorization, solve) against the number of DOFs, neo-Hookean block, Q8, SparseLU + METIS.
// Prints a table and the fitted growth exponent of each part (t ~ DOFs^alpha).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "femdem/fem/laws.hpp"
#include "femdem/fem/solver.hpp"

using namespace femdem::fem;

namespace {

struct Row {
  int n = 0, dofs = 0;
  double assembly = 0, analysis = 0, factorization = 0, solve = 0;
};

double slope(const std::vector<Row>& rows, double Row::*field) {
  // Least-squares fit of log t = a + alpha log N over the rows with measurable times.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int m = 0;
  for (const auto& r : rows) {
    if (r.*field <= 1e-5) continue;
    const double x = std::log(double(r.dofs)), y = std::log(r.*field);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++m;
  }
  return m < 2 ? NAN : (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {10, 14, 20, 28, 40, 57, 80, 113, 129};
  SparseOrdering ordering = SparseOrdering::metis;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--help")) {
      std::printf(
          "usage: fem-bench [--quick]\n  times one Newton iteration of a neo-Hookean Q8 "
          "block (n x n elements) up to ~1e5 DOFs; --quick stops at ~2e4 DOFs;\n  --eigen-metis "
          "uses "
          "Eigen::MetisOrdering inside SparseLU instead of the METIS renumbering\n");
      return 0;
    }
    if (!std::strcmp(argv[i], "--quick")) sizes = {10, 14, 20, 28, 40, 57};
    if (!std::strcmp(argv[i], "--eigen-metis")) ordering = SparseOrdering::eigen_metis;
  }
  std::vector<Row> rows;
  std::printf("ordering: %s\n", ordering == SparseOrdering::metis
                                    ? "METIS_NodeND renumbering + SparseLU"
                                    : "SparseLU<MetisOrdering>");
  std::printf("%6s %8s %12s %12s %14s %10s\n", "n", "DOFs", "assembly_s", "analysis_s",
              "factorize_s", "solve_s");
  for (int n : sizes) {
    Mesh mesh = make_rectangle_mesh({1.0, 1.0, n, n, ElementType::Q8, {}});
    NewtonOptions opt;
    opt.line_search = false;
    opt.ordering = ordering;
    opt.residual_tolerance = 1e-10;
    StaticSolver solver(
        mesh, Kinematics::large,
        {{"domain", std::make_shared<PointwiseMaterial>(make_neo_hookean({100.0, 0.3}))}}, opt);
    Stage s;
    s.displacements.push_back(
        {"bottom", {ImposedComponent{true, 0, 0}, ImposedComponent{true, 0, 0}}});
    s.displacements.push_back(
        {"top", {ImposedComponent{true, 0.1 / n, 0}, ImposedComponent{true, -0.2 / n, 0}}});
    IncrementReport report;
    solver.run_stage(s, [&](const IncrementReport& r) {
      if (report.history.empty()) report = r;
    });
    if (report.cuts > 0) std::printf("warning: the increment was cut; timings are of the retry\n");
    // The top moves by a fifth of an element height, so that no element inverts at the first
    // iteration (the increment would be cut). Iteration 0 carries the one-off symbolic analysis;
    // iteration 1 is a typical one (the assembly timed there is the one at its start point, with
    // tangent).
    Row row;
    row.n = n;
    row.dofs = 2 * static_cast<int>(mesh.nodes.size()) - 2 * 2 * (2 * n + 1);
    const auto& h = report.history;
    const auto& it = h.size() > 1 ? h[1] : h[0];
    row.assembly = it.assembly_seconds;
    row.analysis = h[0].analysis_seconds;
    if (std::getenv("FEM_BENCH_DEBUG"))
      for (const auto& x : h)
        std::printf("  cuts %d it %d: assembly %g analysis %g factorization %g solve %g\n",
                    report.cuts, x.iteration, x.assembly_seconds, x.analysis_seconds,
                    x.factorization_seconds, x.solve_seconds);
    row.factorization = it.factorization_seconds;
    row.solve = it.solve_seconds;
    rows.push_back(row);
    std::printf("%6d %8d %12.4f %12.4f %14.4f %10.4f\n", row.n, row.dofs, row.assembly,
                row.analysis, row.factorization, row.solve);
    std::fflush(stdout);
  }
  std::printf(
      "growth exponents (t ~ DOFs^alpha): assembly %.2f, analysis %.2f, factorization %.2f, solve "
      "%.2f\n",
      slope(rows, &Row::assembly), slope(rows, &Row::analysis), slope(rows, &Row::factorization),
      slope(rows, &Row::solve));
  return 0;
}
