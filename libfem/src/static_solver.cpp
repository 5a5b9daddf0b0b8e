// The quasi-static Newton-Raphson solver.
#include <algorithm>
#include <iostream>  // before MetisSupport, which forgets it
#include <Eigen/MetisSupport>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseLU>
#include <metis.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <map>
#include <ostream>

#include "anderson_accelerator.hpp"
#include "element_kernel.hpp"
#include "femdem/fem/solver.hpp"

namespace femdem::fem {

NewtonStrategy newton_strategy_from_string(const std::string& name) {
  if (name == "full") return NewtonStrategy::full;
  if (name == "modified") return NewtonStrategy::modified;
  if (name == "initial") return NewtonStrategy::initial;
  throw Error("unknown Newton strategy '" + name + "' (expected full, modified or initial)");
}

std::string to_string(NewtonStrategy s) {
  switch (s) {
    case NewtonStrategy::full:
      return "full";
    case NewtonStrategy::modified:
      return "modified";
    case NewtonStrategy::initial:
      return "initial";
  }
  return "?";
}

std::string to_string(PathControl control) {
  switch (control) {
    case PathControl::none:
      return "none";
    case PathControl::displacement:
      return "displacement";
    case PathControl::arc_length:
      return "arc_length";
  }
  return "?";
}

PathControl path_control_from_string(const std::string& name) {
  if (name == "none") return PathControl::none;
  if (name == "displacement") return PathControl::displacement;
  if (name == "arc_length") return PathControl::arc_length;
  throw Error("unknown path-following control '" + name +
              "' (expected none, displacement or arc_length)");
}

std::string to_string(AttemptFailure reason) {
  switch (reason) {
    case AttemptFailure::max_iterations:
      return "max_iterations reached";
    case AttemptFailure::cycling:
      return "cycling (no decrease of |R|)";
    case AttemptFailure::residual_growing:
      return "residual growing";
    case AttemptFailure::non_finite:
      return "non-finite residual or correction";
    case AttemptFailure::line_search_failed:
      return "line search failed";
    case AttemptFailure::factorization_failed:
      return "factorization failed";
    case AttemptFailure::material_failure:
      return "material evaluation failure";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One material model with the elements and Gauss points it serves.
struct MaterialBlock {
  std::shared_ptr<MaterialModel> model;
  std::vector<int> elements;
  std::vector<std::size_t> points;  // global point indices, block order
  std::vector<Mat2> F, P;
  std::vector<Mat4> A;
};

// A prescribed DOF of the current stage: u = base + total * tau / duration + rate * tau
// (+ increment(tau) for node-wise prescriptions).
struct PrescribedDof {
  int dof = 0;
  double base = 0.0, total = 0.0, rate = 0.0;
  std::function<double(double)> increment;
};

struct PressureEdge {
  const BoundaryEdge* edge;
  double start, end;
};

struct TractionEdge {
  const BoundaryEdge* edge;
  Vec2 start, end;
};

// NewtonOptions::absolute_tolerance in force units: times stress_scale x the mesh's largest
// side (unit thickness) when a stress scale is given.
double absolute_force_bound(const Mesh& mesh, const NewtonOptions& options) {
  if (!(options.stress_scale > 0)) return options.absolute_tolerance;
  Vec2 low = Vec2::Constant(std::numeric_limits<double>::infinity()), high = -low;
  for (const Vec2& x : mesh.nodes) {
    low = low.cwiseMin(x);
    high = high.cwiseMax(x);
  }
  const double length = mesh.nodes.empty() ? 1.0 : (high - low).maxCoeff();
  return options.absolute_tolerance * options.stress_scale * length;
}

}  // namespace

struct StaticSolver::Impl {
  Mesh mesh;
  Kinematics kinematics;
  NewtonOptions options;
  double absolute_force = 0.0;  // options.absolute_tolerance as a force (absolute_force_bound)
  std::vector<detail::ElementGeometry> geometry;
  std::vector<std::size_t> offsets;  // first point of each element
  std::vector<int> element_of_point;
  std::vector<MaterialBlock> blocks;
  std::vector<int> block_of_element, block_offset_of_element;  // local index of first point

  // Unknowns: 2 displacements per node (n_u of them), then the node fields of an element
  // formulation (if any) in node order, then its element fields in element order.
  int n_dof = 0, n_u = 0;
  std::shared_ptr<const ElementFormulation> formulation;
  std::vector<int> node_field_first, element_field_first;  // -1: none
  std::vector<std::vector<int>> dofs_of_element;
  Eigen::VectorXd u, reaction_force;
  Eigen::VectorXd u_nodal;  // displacement part of u, kept only with a formulation
  std::vector<Mat2> F_conv, P_conv, F_trial, P_trial;
  double time = 0.0;
  int increments = 0;

  // Progress of the stage being run (members, not locals, so that state() between increments
  // captures the step-size control: a restart continues with the same increments).
  std::string stage_name;  // empty: no stage in progress
  double stage_tau = 0.0, next_dt = 0.0;
  int stage_cuts = 0;
  Eigen::VectorXd stage_start_u;  // the bases of the prescribed DOFs
  // Path following (Stage::path_following): the nominal and next control increment (0: not yet
  // set by the stage's first increment), the fixed-tau approach of the stage's end, converged
  // increments of the stage.
  double path_nominal = 0.0, path_next = 0.0;
  bool path_ending = false;
  int stage_increments = 0;
  // The last converged increment ended at the noise floor: the next one stalls sooner
  // (NewtonOptions::stall_iterations_at_floor).
  bool last_accepted_at_floor = false;
  // The attempt in progress: the constraint c . (w - u) = dl (c over every DOF, zero on the
  // extra fields), and the tau it converged to.
  Eigen::VectorXd control;
  double attempt_tau = 0.0;
  // dR/dtau (every DOF) at the last tangent assembly, computed only while path-controlled.
  bool want_load_derivative = false;
  Eigen::VectorXd load_derivative;
  // Set by set_state(): the next run_stage() of this stage continues it.
  bool resume_pending = false;
  std::vector<double> resume_tangent;

  // For the divergence diagnosis only (never read on a converging path, not part of the state):
  // the failed attempts of the increment in progress, and what newton() left of the last one.
  std::vector<FailedAttempt> failed_attempts;
  FailedAttempt attempt_failure;
  std::vector<IterationReport> attempt_history;
  Eigen::VectorXd attempt_residual;          // free residual where it stopped (empty: none)
  std::vector<FlaggedPoint> attempt_points;  // the materials' notes at the failure
  // Per block: evaluated by the last assemble() (a block not reached has stale notes).
  std::vector<char> block_evaluated;
  // Global points with a non-finite stress found by the last assemble().
  std::vector<std::size_t> non_finite_points;

  // Stage data.
  const Stage* stage = nullptr;
  std::vector<int> free_of_dof;
  int n_free = 0;
  std::vector<PrescribedDof> prescribed;
  std::vector<PressureEdge> pressure_edges;
  std::vector<TractionEdge> traction_edges;
  std::vector<std::pair<int, Vec2>> body_elements;  // element, force per area
  Eigen::SparseMatrix<double> K;
  std::vector<std::vector<int>> slots;  // per element: (2n)^2 value indices, -1 if constrained
  // With SparseOrdering::metis the free DOFs are numbered in METIS nested-dissection order, so
  // the factorization needs no further ordering.
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::NaturalOrdering<int>> lu;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::MetisOrdering<int>> lu_eigen_metis;
  bool analyzed = false, factorized = false;
  double ordering_seconds = 0.0;  // pattern + METIS renumbering of the stage, reported once

  const std::vector<int>& element_dofs(int e) const { return dofs_of_element[e]; }

  // Numbers the unknowns: the displacements, then the formulation's fields.
  void number_dofs() {
    n_u = 2 * static_cast<int>(mesh.nodes.size());
    n_dof = n_u;
    if (formulation) {
      formulation->check(mesh);
      const int nf = formulation->node_field_size(), ef = formulation->element_field_size();
      if (nf < 0 || ef < 0 || nf + ef == 0)
        throw Error("element formulation '" + formulation->name() + "' has no extra field");
      node_field_first.assign(mesh.nodes.size(), -1);
      if (nf > 0)
        for (const auto& el : mesh.elements)
          for (int a : formulation->field_nodes(el)) {
            if (a < 0 || a >= static_cast<int>(el.nodes.size()))
              throw Error("element formulation '" + formulation->name() +
                          "': field node out of range in element " + std::to_string(el.id));
            node_field_first[el.nodes[a]] = 0;
          }
      for (auto& f : node_field_first)
        if (f == 0) {
          f = n_dof;
          n_dof += nf;
        }
      element_field_first.assign(mesh.elements.size(), -1);
      if (ef > 0)
        for (auto& f : element_field_first) {
          f = n_dof;
          n_dof += ef;
        }
    }
    dofs_of_element.assign(mesh.elements.size(), {});
    for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
      auto& d = dofs_of_element[e];
      const auto& el = mesh.elements[e];
      for (int n : el.nodes) {
        d.push_back(2 * n);
        d.push_back(2 * n + 1);
      }
      if (!formulation) continue;
      for (int a : formulation->field_nodes(el))
        for (int c = 0; c < formulation->node_field_size(); ++c)
          d.push_back(node_field_first[el.nodes[a]] + c);
      for (int c = 0; c < formulation->element_field_size(); ++c)
        d.push_back(element_field_first[e] + c);
    }
  }

  // Initial values of the extra fields.
  void initialize_fields() {
    if (!formulation) return;
    const int nf = formulation->node_field_size(), ef = formulation->element_field_size();
    for (std::size_t n = 0; n < node_field_first.size(); ++n)
      if (node_field_first[n] >= 0)
        formulation->initial_node_field(mesh, int(n),
                                        std::span<double>(u.data() + node_field_first[n], nf));
    for (std::size_t e = 0; e < element_field_first.size(); ++e)
      if (ef > 0)
        formulation->initial_element_field(
            mesh, int(e), std::span<double>(u.data() + element_field_first[e], ef));
  }

  int slot_of(int row_free, int col_free) const {
    // Column-major: find row row_free in column col_free.
    const int* inner = K.innerIndexPtr();
    const int b = K.outerIndexPtr()[col_free], e = K.outerIndexPtr()[col_free + 1];
    const int* it = std::lower_bound(inner + b, inner + e, row_free);
    if (it == inner + e || *it != row_free) return -1;
    return static_cast<int>(it - inner);
  }

  void setup_stage(const Stage& s) {
    stage = &s;
    if (!(s.duration > 0) || s.increments < 1)
      throw Error("stage '" + s.name + "': duration > 0 and increments >= 1 required");
    std::map<int, PrescribedDof> by_dof;
    for (const auto& d : s.displacements) {
      const auto& g = mesh.group(d.group);
      for (int c = 0; c < 2; ++c) {
        if (!d.component[c].active) continue;
        for (int n : g.nodes) {
          const int dof = 2 * n + c;
          by_dof[dof] = {dof, stage_start_u(dof), d.component[c].total, d.component[c].rate, {}};
        }
      }
    }
    for (const auto& nd : s.node_displacements) {
      if (nd.node < 0 || nd.node >= static_cast<int>(mesh.nodes.size()) || nd.component < 0 ||
          nd.component > 1)
        throw Error("stage '" + s.name + "': imposed node displacement out of range");
      const int dof = 2 * nd.node + nd.component;
      by_dof[dof] = {dof, stage_start_u(dof), 0.0, 0.0, nd.increment};
    }
    for (const auto& nf : s.node_fields) {
      if (!formulation || formulation->node_field_size() == 0)
        throw Error("stage '" + s.name + "': node-field condition on group '" + nf.group +
                    "' but the solver has no element formulation with a node field");
      if (nf.component < 0 || nf.component >= formulation->node_field_size())
        throw Error("stage '" + s.name + "': node-field component " + std::to_string(nf.component) +
                    " out of range (formulation '" + formulation->name() + "' has " +
                    std::to_string(formulation->node_field_size()) + ")");
      for (int n : mesh.group(nf.group).nodes) {
        if (node_field_first[n] < 0) continue;
        const int dof = node_field_first[n] + nf.component;
        by_dof[dof] = {dof, stage_start_u(dof), nf.total, 0.0, {}};
      }
    }
    // Nodes outside every element (e.g. geometry points) are held.
    std::vector<char> used(mesh.nodes.size(), 0);
    for (const auto& el : mesh.elements)
      for (int n : el.nodes) used[n] = 1;
    for (std::size_t n = 0; n < used.size(); ++n)
      if (!used[n])
        for (int c = 0; c < 2; ++c)
          by_dof.try_emplace(2 * n + c,
                             PrescribedDof{int(2 * n + c), stage_start_u(2 * n + c), 0.0, 0.0, {}});
    prescribed.clear();
    for (auto& [dof, p] : by_dof) prescribed.push_back(p);

    pressure_edges.clear();
    for (const auto& p : s.pressures) {
      const auto& g = mesh.group(p.group);
      if (g.dim != 1)
        throw Error("stage '" + s.name + "': pressure on group '" + p.group +
                    "' which is not a 1D (boundary) group");
      for (const auto& e : g.edges) pressure_edges.push_back({&e, p.start, p.end});
    }
    traction_edges.clear();
    for (const auto& t : s.tractions) {
      const auto& g = mesh.group(t.group);
      if (g.dim != 1)
        throw Error("stage '" + s.name + "': traction on group '" + t.group +
                    "' which is not a 1D (boundary) group");
      for (const auto& e : g.edges) traction_edges.push_back({&e, t.start, t.end});
    }
    body_elements.clear();
    for (const auto& b : s.body_forces) {
      if (b.group.empty()) {
        for (std::size_t e = 0; e < mesh.elements.size(); ++e)
          body_elements.push_back({int(e), b.value});
      } else {
        const auto& g = mesh.group(b.group);
        if (g.dim != 2)
          throw Error("stage '" + s.name + "': body force on non-2D group '" + b.group + "'");
        for (int e : g.elements) body_elements.push_back({e, b.value});
      }
    }

    // Free DOF numbering and the sparsity pattern of the free-free block.
    free_of_dof.assign(n_dof, 0);
    for (const auto& p : prescribed) free_of_dof[p.dof] = -1;
    n_free = 0;
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) free_of_dof[d] = n_free++;
    if (n_free == 0) throw Error("stage '" + s.name + "': every DOF is prescribed");
    const auto t_order = Clock::now();
    formulation ? build_pattern_from_elements() : build_pattern();
    if (options.ordering == SparseOrdering::metis) {
      renumber_by_metis();
      formulation ? build_pattern_from_elements() : build_pattern();
    }
    ordering_seconds = seconds_since(t_order);
    slots.assign(mesh.elements.size(), {});
    for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
      const auto dofs = element_dofs(int(e));
      const int m = static_cast<int>(dofs.size());
      slots[e].assign(m * m, -1);
      for (int r = 0; r < m; ++r)
        for (int c = 0; c < m; ++c)
          if (free_of_dof[dofs[r]] >= 0 && free_of_dof[dofs[c]] >= 0)
            slots[e][r * m + c] = slot_of(free_of_dof[dofs[r]], free_of_dof[dofs[c]]);
    }
    analyzed = false;
    factorized = false;
  }

  // Pattern of the free-free block from the node graph (two nodes are coupled when they share
  // an element): each column is filled once, in increasing row order, without the duplicate
  // triplets of an element-by-element build.
  void build_pattern() {
    std::vector<std::vector<int>> neighbours(mesh.nodes.size());
    for (const auto& el : mesh.elements)
      for (int a : el.nodes)
        neighbours[a].insert(neighbours[a].end(), el.nodes.begin(), el.nodes.end());
    std::vector<int> dof_of_free(n_free);
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) dof_of_free[free_of_dof[d]] = d;
    Eigen::VectorXi per_column(n_free);
    std::vector<std::vector<int>> rows(n_free);
    for (auto& nb : neighbours) {
      std::sort(nb.begin(), nb.end());
      nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    }
    for (int c = 0; c < n_free; ++c) {
      auto& r = rows[c];
      for (int b : neighbours[dof_of_free[c] / 2])
        for (int k = 0; k < 2; ++k)
          if (free_of_dof[2 * b + k] >= 0) r.push_back(free_of_dof[2 * b + k]);
      std::sort(r.begin(), r.end());
      per_column(c) = static_cast<int>(r.size());
    }
    K = Eigen::SparseMatrix<double>(n_free, n_free);
    K.reserve(per_column);
    for (int c = 0; c < n_free; ++c)
      for (int r : rows[c]) K.insert(r, c) = 0.0;
    K.makeCompressed();
  }

  // The same pattern for any DOF layout (a formulation's fields): two DOFs are coupled when
  // they belong to the same element.
  void build_pattern_from_elements() {
    std::vector<std::vector<int>> elements_of_dof(n_dof);
    for (std::size_t e = 0; e < dofs_of_element.size(); ++e)
      for (int d : dofs_of_element[e]) elements_of_dof[d].push_back(int(e));
    std::vector<int> dof_of_free(n_free);
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) dof_of_free[free_of_dof[d]] = d;
    Eigen::VectorXi per_column(n_free);
    std::vector<std::vector<int>> rows(n_free);
    for (int c = 0; c < n_free; ++c) {
      auto& r = rows[c];
      for (int e : elements_of_dof[dof_of_free[c]])
        for (int d : dofs_of_element[e])
          if (free_of_dof[d] >= 0) r.push_back(free_of_dof[d]);
      std::sort(r.begin(), r.end());
      r.erase(std::unique(r.begin(), r.end()), r.end());
      per_column(c) = static_cast<int>(r.size());
    }
    K = Eigen::SparseMatrix<double>(n_free, n_free);
    K.reserve(per_column);
    for (int c = 0; c < n_free; ++c)
      for (int r : rows[c]) K.insert(r, c) = 0.0;
    K.makeCompressed();
  }

  // Nested-dissection renumbering of the free DOFs from the (symmetric) pattern of K.
  void renumber_by_metis() {
    std::vector<idx_t> xadj(n_free + 1, 0), adjncy;
    adjncy.reserve(K.nonZeros());
    for (int j = 0; j < n_free; ++j) {
      for (Eigen::SparseMatrix<double>::InnerIterator it(K, j); it; ++it)
        if (it.row() != j) adjncy.push_back(static_cast<idx_t>(it.row()));
      xadj[j + 1] = static_cast<idx_t>(adjncy.size());
    }
    idx_t n = n_free;
    std::vector<idx_t> perm(n_free), iperm(n_free);
    idx_t opts[METIS_NOPTIONS];
    METIS_SetDefaultOptions(opts);
    if (n_free > 1 && METIS_NodeND(&n, xadj.data(), adjncy.data(), nullptr, opts, perm.data(),
                                   iperm.data()) != METIS_OK)
      throw Error("METIS_NodeND failed on the stiffness pattern");
    if (n_free == 1) iperm[0] = 0;
    for (auto& f : free_of_dof)
      if (f >= 0) f = static_cast<int>(iperm[f]);
    if (formulation) delay_element_fields();
  }

  // Element fields of a mixed formulation (Lagrange multipliers) have a zero diagonal: taken
  // early, as nested dissection tends to take such weakly connected unknowns, they force row
  // pivoting and a large fill. Each one is moved just after the last of its element's other
  // unknowns, where its pivot is the (non-zero) Schur complement.
  void delay_element_fields() {
    const int ef = formulation->element_field_size();
    if (ef == 0) return;
    std::vector<double> key(n_dof, -1.0);
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) key[d] = free_of_dof[d];
    for (std::size_t e = 0; e < dofs_of_element.size(); ++e) {
      double last = -1.0;
      const int first_field = element_field_first[e];
      for (int d : dofs_of_element[e])
        if ((d < first_field || d >= first_field + ef) && free_of_dof[d] >= 0)
          last = std::max(last, key[d]);
      for (int c = 0; c < ef; ++c)
        if (free_of_dof[first_field + c] >= 0)
          key[first_field + c] = last + 0.5 + 0.01 * (c + 1) / (ef + 1);
    }
    std::vector<int> order;
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) order.push_back(d);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
    for (int i = 0; i < static_cast<int>(order.size()); ++i) free_of_dof[order[i]] = i;
  }

  // du/dtau of a prescribed DOF at tau (node-wise prescriptions by a central difference).
  double prescribed_rate(const PrescribedDof& p, double tau) const {
    double r = p.total / stage->duration + p.rate;
    if (p.increment) {
      const double h = 1e-6 * stage->duration;
      r += (p.increment(tau + h) - p.increment(tau - h)) / (2 * h);
    }
    return r;
  }

  void apply_prescribed(Eigen::VectorXd& w, double tau) const {
    for (const auto& p : prescribed) {
      double v = p.base + p.total * tau / stage->duration + p.rate * tau;
      if (p.increment) v += p.increment(tau);
      w(p.dof) = v;
    }
  }

  // Internal and external forces (all DOFs) at w; tangent on free DOFs if requested.
  void assemble(const Eigen::VectorXd& w, double tau, bool tangent, Eigen::VectorXd& fint,
                Eigen::VectorXd& fext) {
    const auto request = tangent ? TangentRequest::consistent : TangentRequest::none;
    block_evaluated.assign(blocks.size(), 0);
    non_finite_points.clear();
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
      auto& b = blocks[bi];
      std::size_t k = 0;
      for (int e : b.elements) {
        const auto& dofs = element_dofs(e);
        const auto& g = geometry[e];
        Eigen::VectorXd ue(2 * g.n_nodes);
        for (int i = 0; i < 2 * g.n_nodes; ++i) ue(i) = w(dofs[i]);
        for (std::size_t q = 0; q < g.weight.size(); ++q)
          b.F[k++] = detail::deformation_gradient(g, int(q), ue);
      }
      block_evaluated[bi] = 1;  // before the call: its notes describe this call, even if it throws
      b.model->evaluate(b.F, b.P, tangent ? std::span<Mat4>(b.A) : std::span<Mat4>(), request);
      for (std::size_t i = 0; i < b.points.size(); ++i) {
        if (!b.P[i].allFinite()) non_finite_points.push_back(b.points[i]);
        F_trial[b.points[i]] = b.F[i];
        P_trial[b.points[i]] = b.P[i];
      }
      if (!non_finite_points.empty()) {
        const std::size_t p = non_finite_points.front();
        const int e = element_of_point[p];
        throw EvaluationFailure("material '" + b.model->name() +
                                "' returned a non-finite stress (element " +
                                std::to_string(mesh.elements[e].id) + ", Gauss point " +
                                std::to_string(p - offsets[e]) + ")");
      }
    }
    fint.setZero(n_dof);
    fext.setZero(n_dof);
    if (tangent) std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), 0.0);
    double* values = K.valuePtr();
    // Path following: dR/dtau = K_free,prescribed du_p/dtau - df_ext/dtau, from the same element
    // matrices (the columns of the prescribed DOFs, which the free-free K leaves out).
    const bool load_derivative_wanted = tangent && want_load_derivative;
    Eigen::VectorXd rate_of_dof;
    if (load_derivative_wanted) {
      load_derivative.setZero(n_dof);
      rate_of_dof.setZero(n_dof);
      for (const auto& p : prescribed) rate_of_dof(p.dof) = prescribed_rate(p, tau);
    }
    for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
      const auto& dofs = element_dofs(int(e));
      const int m = static_cast<int>(dofs.size());
      Eigen::VectorXd fe;
      Eigen::MatrixXd Ke;
      element_internal(int(e), w, tangent, fe, tangent ? &Ke : nullptr);
      for (int r = 0; r < m; ++r) fint(dofs[r]) += fe(r);
      if (tangent) {
        const auto& sl = slots[e];
        for (int r = 0; r < m; ++r)
          for (int c = 0; c < m; ++c)
            if (sl[r * m + c] >= 0) values[sl[r * m + c]] += Ke(r, c);
      }
      if (load_derivative_wanted)
        for (int c = 0; c < m; ++c)
          if (free_of_dof[dofs[c]] < 0 && rate_of_dof(dofs[c]) != 0.0)
            for (int r = 0; r < m; ++r) load_derivative(dofs[r]) += Ke(r, c) * rate_of_dof(dofs[c]);
    }
    // Follower pressure: f_ext on current geometry, load stiffness -df_ext/du in K.
    Eigen::VectorXd f;
    Eigen::MatrixXd dfdx;
    for (const auto& pe : pressure_edges) {
      const double p = pe.start + (pe.end - pe.start) * tau / stage->duration;
      const auto& nodes = pe.edge->nodes;
      std::vector<Vec2> x;
      for (int n : nodes) {
        Vec2 xn = mesh.nodes[n];
        if (kinematics == Kinematics::large) xn += Vec2(w(2 * n), w(2 * n + 1));
        x.push_back(xn);
      }
      const bool stiffness = tangent && kinematics == Kinematics::large;
      follower_pressure_force(pe.edge->type, x, p, f, stiffness ? &dfdx : nullptr);
      for (std::size_t a = 0; a < nodes.size(); ++a)
        for (int i = 0; i < 2; ++i) fext(2 * nodes[a] + i) += f(2 * a + i);
      if (load_derivative_wanted) {
        // f is linear in p: df/dtau = (end - start) / duration f(p = 1); and the load stiffness
        // on the prescribed columns.
        if (pe.end != pe.start) {
          Eigen::VectorXd f_unit;
          follower_pressure_force(pe.edge->type, x, 1.0, f_unit, nullptr);
          const double dp = (pe.end - pe.start) / stage->duration;
          for (std::size_t a = 0; a < nodes.size(); ++a)
            for (int i = 0; i < 2; ++i) load_derivative(2 * nodes[a] + i) -= dp * f_unit(2 * a + i);
        }
        if (stiffness)
          for (std::size_t b = 0; b < nodes.size(); ++b)
            for (int k = 0; k < 2; ++k) {
              const double rate = rate_of_dof(2 * nodes[b] + k);
              if (rate == 0.0) continue;
              for (std::size_t a = 0; a < nodes.size(); ++a)
                for (int i = 0; i < 2; ++i)
                  load_derivative(2 * nodes[a] + i) -= dfdx(2 * a + i, 2 * b + k) * rate;
            }
      }
      if (stiffness)
        for (std::size_t a = 0; a < nodes.size(); ++a)
          for (int i = 0; i < 2; ++i)
            for (std::size_t b = 0; b < nodes.size(); ++b)
              for (int k = 0; k < 2; ++k) {
                const int r = free_of_dof[2 * nodes[a] + i], c = free_of_dof[2 * nodes[b] + k];
                if (r < 0 || c < 0) continue;
                const int s = slot_of(r, c);
                if (s >= 0) values[s] -= dfdx(2 * a + i, 2 * b + k);
              }
    }
    // Dead tractions on the reference boundary.
    Eigen::VectorXd N, dN;
    for (const auto& te : traction_edges) {
      const Vec2 t = te.start + (te.end - te.start) * (tau / stage->duration);
      const auto& nodes = te.edge->nodes;
      for (const auto& [s, wq] : gauss_legendre(3)) {
        line_shape_functions(te.edge->type, s, N, dN);
        Vec2 dX = Vec2::Zero();
        for (std::size_t a = 0; a < nodes.size(); ++a) dX += dN(a) * mesh.nodes[nodes[a]];
        const double ds = dX.norm() * wq;
        for (std::size_t a = 0; a < nodes.size(); ++a)
          for (int i = 0; i < 2; ++i) fext(2 * nodes[a] + i) += N(a) * t(i) * ds;
        if (load_derivative_wanted) {
          const Vec2 dt_dtau = (te.end - te.start) / stage->duration;
          for (std::size_t a = 0; a < nodes.size(); ++a)
            for (int i = 0; i < 2; ++i) load_derivative(2 * nodes[a] + i) -= N(a) * dt_dtau(i) * ds;
        }
      }
    }
    for (const auto& [e, bf] : body_elements) {
      const auto& g = geometry[e];
      const auto& nodes = mesh.elements[e].nodes;
      for (std::size_t q = 0; q < g.weight.size(); ++q)
        for (int a = 0; a < g.n_nodes; ++a)
          for (int i = 0; i < 2; ++i) fext(2 * nodes[a] + i) += g.N[q](a) * bf(i) * g.weight[q];
    }
  }

  // Internal force (and tangent) of element e at w from the material response in the blocks
  // (evaluated at w by the caller): the classical part, then the formulation's.
  void element_internal(int e, const Eigen::VectorXd& w, bool tangent, Eigen::VectorXd& fe,
                        Eigen::MatrixXd* Ke) const {
    const auto& g = geometry[e];
    const int mu = 2 * g.n_nodes;
    const auto& dofs = element_dofs(e);
    const int m = static_cast<int>(dofs.size());
    const auto& b = blocks[block_of_element[e]];
    const int first = block_offset_of_element[e];
    Eigen::VectorXd fu = Eigen::VectorXd::Zero(mu);
    Eigen::MatrixXd Ku;
    if (tangent) Ku.setZero(mu, mu);
    for (std::size_t q = 0; q < g.weight.size(); ++q)
      detail::add_point_contribution(g, int(q), kinematics, b.P[first + q],
                                     tangent ? &b.A[first + q] : nullptr, fu,
                                     tangent ? &Ku : nullptr);
    if (!formulation) {
      fe = std::move(fu);
      if (tangent) *Ke = std::move(Ku);
      return;
    }
    fe.setZero(m);
    fe.head(mu) = fu;
    if (tangent) {
      Ke->setZero(m, m);
      Ke->topLeftCorner(mu, mu) = Ku;
    }
    Eigen::VectorXd xe(m);
    for (int i = 0; i < m; ++i) xe(i) = w(dofs[i]);
    std::vector<Vec2> X;
    for (int n : mesh.elements[e].nodes) X.push_back(mesh.nodes[n]);
    FormulationElement fe_view;
    fe_view.index = e;
    fe_view.element = &mesh.elements[e];
    fe_view.reference_nodes = &X;
    fe_view.dofs = &xe;
    fe_view.P = std::span<const Mat2>(b.P.data() + first, g.weight.size());
    if (tangent) fe_view.A = std::span<const Mat4>(b.A.data() + first, g.weight.size());
    fe_view.kinematics = kinematics;
    formulation->add_element(fe_view, fe, Ke);
  }

  Eigen::VectorXd free_part(const Eigen::VectorXd& full) const {
    Eigen::VectorXd r(n_free);
    for (int d = 0; d < n_dof; ++d)
      if (free_of_dof[d] >= 0) r(free_of_dof[d]) = full(d);
    return r;
  }

  bool wants_tangent(int iteration) const {
    switch (options.strategy) {
      case NewtonStrategy::full:
        return true;
      case NewtonStrategy::modified:
        return iteration == 0;
      case NewtonStrategy::initial:
        return iteration == 0 && !factorized;
    }
    return true;
  }

  // One increment attempt to tau_new; on success w holds the solution.
  // Displacement increment of the last converged increment of this stage, the predictor.
  Eigen::VectorXd last_du;
  double last_dt = 0.0;

  // Sum over the prescribed DOFs of c_p du_p/dtau: the constraint's derivative through tau.
  double control_rate(double tau) const {
    double c_tau = 0.0;
    for (const auto& p : prescribed)
      if (control(p.dof) != 0.0) c_tau += control(p.dof) * prescribed_rate(p, tau);
    return c_tau;
  }

  // control_increment > 0: path-controlled (tau_new is then ignored: tau is an unknown fixed by
  // control . (w - u) = control_increment; it converges to attempt_tau).
  bool newton(double tau_new, double dt, Eigen::VectorXd& w, Eigen::VectorXd& fint,
              Eigen::VectorXd& fext, IncrementReport& report, double control_increment = 0.0) {
    // Linear extrapolation of the previous increment: softening problems converge in far
    // fewer iterations than from the last state with only the boundary moved. Path-controlled:
    // scaled to satisfy the constraint exactly (run_stage checks control . last_du > 0).
    const bool by_path = control_increment > 0;
    double tau = tau_new;
    w = u;
    if (by_path) {
      const double ratio = control_increment / control.dot(last_du);
      w += ratio * last_du;
      tau = stage_tau + ratio * last_dt;
    } else if (last_dt > 0) {
      w += (dt / last_dt) * last_du;
    }
    apply_prescribed(w, tau);
    want_load_derivative = by_path;
    auto constraint = [&](const Eigen::VectorXd& v) {
      return control.dot(v - u) - control_increment;
    };
    report.history.clear();
    // Every failure path records why (for the diagnosis if the step ends below its minimum):
    // `last` is the iteration where it stopped, `residual` the free residual there, if any.
    auto fail = [&](AttemptFailure reason, const IterationReport* last,
                    const Eigen::VectorXd* residual, std::string message) {
      record_failure(by_path ? control_increment : dt, reason, report.history, last, residual,
                     std::move(message));
      return false;
    };
    try {
      auto t0 = Clock::now();
      bool have_tangent = wants_tangent(0);
      assemble(w, tau, have_tangent, fint, fext);
      double assembly_time = seconds_since(t0);
      Eigen::VectorXd R = free_part(fint - fext);
      double energy0 = -1.0;
      double best_residual = std::numeric_limits<double>::infinity();
      AndersonAccelerator accelerator(by_path ? 0 : options.anderson_depth);
      int since_best = 0;  // iterations since |R| last fell below stall_decrease x the best
      const int stall_window = last_accepted_at_floor && options.stall_iterations_at_floor > 0
                                   ? options.stall_iterations_at_floor
                                   : options.stall_iterations;
      for (int it = 0;; ++it) {
        IterationReport ir;
        ir.iteration = it;
        ir.residual_norm = R.norm();
        ir.max_residual = R.size() ? R.cwiseAbs().maxCoeff() : 0.0;
        ir.reference_force = std::max(fint.norm(), fext.norm());
        ir.assembly_seconds = assembly_time;
        const bool residual_ok =
            ir.residual_norm <= options.residual_tolerance * ir.reference_force ||
            ir.residual_norm <= absolute_force;
        const bool energy_ok =
            options.energy_tolerance <= 0 || it == 0 ||
            report.history.back().energy_norm <= options.energy_tolerance * std::max(energy0, 0.0);
        if (!std::isfinite(ir.residual_norm))
          return fail(AttemptFailure::non_finite, &ir, &R, "non-finite residual");
        const bool constraint_ok = !by_path || std::abs(constraint(w)) <= 1e-8 * control_increment;
        if (residual_ok && energy_ok && constraint_ok) {
          attempt_tau = tau;
          report.iterations = it;
          report.history.push_back(ir);
          log(ir, true);
          return true;
        }
        if (it >= options.max_iterations) {
          report.history.push_back(ir);
          log(ir, false);
          return fail(AttemptFailure::max_iterations, &ir, &R,
                      "max_iterations = " + std::to_string(options.max_iterations) + " reached");
        }
        if (ir.residual_norm < options.stall_decrease * best_residual) {
          best_residual = ir.residual_norm;
          since_best = 0;
        } else if (options.stall_iterations > 0 && ++since_best >= stall_window) {
          report.history.push_back(ir);
          if (ir.residual_norm <= options.stall_accept * ir.reference_force && constraint_ok) {
            // At the noise floor of the material response, and close enough: accepted.
            attempt_tau = tau;
            report.iterations = it;
            report.accepted_at_floor = true;
            log(ir, true);
            return true;
          }
          log(ir, false);
          return fail(AttemptFailure::cycling, &ir, &R,
                      "|R| not below " + std::to_string(options.stall_decrease) +
                          " x its best for " + std::to_string(stall_window) +
                          (stall_window == options.stall_iterations
                               ? " iterations (stall_iterations)"
                               : " iterations (stall_iterations_at_floor)"));
        }
        if (it > 2 &&
            ir.residual_norm > 1e10 * std::max(report.history[0].residual_norm, ir.reference_force))
          return fail(AttemptFailure::residual_growing, &ir, &R,
                      "|R| grew by more than 1e10 over the first iteration's");
        if (have_tangent) {
          const bool eigen_metis = options.ordering == SparseOrdering::eigen_metis;
          if (!analyzed) {
            t0 = Clock::now();
            eigen_metis ? lu_eigen_metis.analyzePattern(K) : lu.analyzePattern(K);
            analyzed = true;
            ir.analysis_seconds = seconds_since(t0) + ordering_seconds;
          }
          t0 = Clock::now();
          eigen_metis ? lu_eigen_metis.factorize(K) : lu.factorize(K);
          if ((eigen_metis ? lu_eigen_metis.info() : lu.info()) != Eigen::Success) {
            factorized = false;
            return fail(AttemptFailure::factorization_failed, &ir, &R,
                        "SparseLU could not factorize the tangent (singular)");
          }
          factorized = true;
          ir.factorization_seconds = seconds_since(t0);
        }
        if (!factorized)
          return fail(AttemptFailure::factorization_failed, &ir, &R,
                      "no factorized tangent to reuse (an earlier factorization failed)");
        t0 = Clock::now();
        auto solve = [&](const Eigen::VectorXd& rhs) {
          return options.ordering == SparseOrdering::eigen_metis
                     ? Eigen::VectorXd(lu_eigen_metis.solve(rhs))
                     : Eigen::VectorXd(lu.solve(rhs));
        };
        Eigen::VectorXd du_free = solve(-R);
        double dtau = 0.0;
        if (by_path) {
          // Bordered system [K q; c_f^T c_tau] [du; dtau] = -[R; g], by two solves with K:
          // du = a + dtau b with K a = -R, K b = -q.
          const Eigen::VectorXd b = solve(-free_part(load_derivative));
          const Eigen::VectorXd c_free = free_part(control);
          const double along_path = c_free.dot(b) + control_rate(tau);
          dtau = -(constraint(w) + c_free.dot(du_free)) / along_path;
          if (!std::isfinite(dtau) || !(std::abs(along_path) > 0))
            return fail(AttemptFailure::non_finite, &ir, &R,
                        "the path-following constraint does not fix tau here (c . du/dtau = 0): "
                        "choose another control");
          du_free += dtau * b;
        }
        ir.solve_seconds = seconds_since(t0);
        if (!du_free.allFinite())
          return fail(AttemptFailure::non_finite, &ir, &R,
                      "the linear solve gave a non-finite correction");
        ir.energy_norm = std::abs(du_free.dot(R));
        if (it == 0) energy0 = ir.energy_norm;
        if (accelerator.depth() > 0) {
          Eigen::VectorXd accelerated = accelerator.correct(free_part(w), du_free);
          ir.accelerated = accelerator.combined();
          du_free = std::move(accelerated);
        }
        Eigen::VectorXd du = Eigen::VectorXd::Zero(n_dof);
        for (int d = 0; d < n_dof; ++d)
          if (free_of_dof[d] >= 0) du(d) = du_free(free_of_dof[d]);
        // Backtracking line search on the residual norm; each trial assembles what the next
        // iteration needs, so an accepted full step costs nothing extra.
        const bool next_tangent = wants_tangent(it + 1);
        double s = 1.0, tau_try = tau;
        Eigen::VectorXd w_try, R_try;
        std::string trial_failure;  // why the last trial could not be evaluated
        t0 = Clock::now();
        for (int ls = 0;; ++ls) {
          w_try = w + s * du;
          if (by_path) {
            tau_try = tau + s * dtau;
            apply_prescribed(w_try, tau_try);
          }
          bool ok = true;
          try {
            assemble(w_try, tau_try, next_tangent, fint, fext);
            R_try = free_part(fint - fext);
            ok = R_try.allFinite();
            if (!ok) trial_failure = "non-finite residual";
          } catch (const EvaluationFailure& e) {
            ok = false;
            trial_failure = e.what();
          }
          // Below the floor the trial is taken even if |R| grew: there the response's noise
          // decides whether |R| falls, and each halving costs an evaluation of every material.
          const bool decrease = ok && (R_try.norm() <= ir.residual_norm ||
                                       R_try.norm() <= options.line_search_floor *
                                                           std::max(fint.norm(), fext.norm()));
          if (decrease || (ok && (!options.line_search || ls >= options.line_search_max))) break;
          if (!ok && (!options.line_search || ls >= options.line_search_max)) {
            ir.step = s;
            return fail(
                AttemptFailure::line_search_failed, &ir, &R,
                (options.line_search ? "every trial step down to " + std::to_string(s) + " failed: "
                                     : "the Newton update failed (line search off): ") +
                    trial_failure);
          }
          s *= 0.5;
        }
        assembly_time = seconds_since(t0);
        ir.step = s;
        // A shortened step: the combination overshot or the response is at its noise; start the
        // history again from the plain correction.
        if (s < 1.0) accelerator.reset();
        report.history.push_back(ir);
        log(ir, false);
        w = w_try;
        R = R_try;
        tau = tau_try;
        have_tangent = next_tangent;
      }
    } catch (const EvaluationFailure& e) {
      if (options.log) *options.log << "    evaluation failed: " << e.what() << "\n";
      return fail(AttemptFailure::material_failure, nullptr, nullptr, e.what());
    }
  }

  // Keeps what the diagnosis needs of a failed attempt (cheap: copies and the materials' notes,
  // only on failure paths).
  void record_failure(double dt, AttemptFailure reason, const std::vector<IterationReport>& history,
                      const IterationReport* last, const Eigen::VectorXd* residual,
                      std::string message) {
    attempt_history = history;
    if (last && (attempt_history.empty() || attempt_history.back().iteration != last->iteration))
      attempt_history.push_back(*last);
    attempt_failure = FailedAttempt{};
    attempt_failure.dt = dt;
    attempt_failure.reason = reason;
    attempt_failure.iterations = last ? last->iteration : 0;
    attempt_failure.residual_ratio =
        last ? last->residual_norm / std::max(last->reference_force, 1e-300)
             : std::numeric_limits<double>::quiet_NaN();
    attempt_failure.message = std::move(message);
    if (residual)
      attempt_residual = *residual;
    else
      attempt_residual.resize(0);
    attempt_points = flagged_points();
    attempt_failure.flagged_points = attempt_points.size();
  }

  // The materials' notes of the last assemble(), mapped to elements and Gauss points, plus the
  // non-finite stresses the solver found itself (for models that do not note them).
  std::vector<FlaggedPoint> flagged_points() const {
    std::vector<FlaggedPoint> flagged;
    std::vector<char> noted(element_of_point.size(), 0);
    auto add = [&](std::size_t p, const std::string& material, std::string note) {
      const int e = element_of_point[p];
      FlaggedPoint f;
      f.element = e;
      f.element_id = mesh.elements[e].id;
      f.point = static_cast<int>(p - offsets[e]);
      f.global_point = p;
      f.position = reference_position(p);
      f.material = material;
      f.note = std::move(note);
      flagged.push_back(std::move(f));
      noted[p] = 1;
    };
    for (std::size_t bi = 0; bi < blocks.size(); ++bi) {
      if (bi >= block_evaluated.size() || !block_evaluated[bi]) continue;
      const auto& b = blocks[bi];
      for (PointNote& n : b.model->trial_notes())
        if (n.point < b.points.size()) add(b.points[n.point], b.model->name(), std::move(n.note));
    }
    for (std::size_t p : non_finite_points)
      if (!noted[p])
        add(p, blocks[block_of_element[element_of_point[p]]].model->name(),
            "non-finite stress (found by the solver)");
    std::stable_sort(flagged.begin(), flagged.end(),
                     [](const FlaggedPoint& a, const FlaggedPoint& b) {
                       return a.global_point < b.global_point;
                     });
    return flagged;
  }

  Vec2 reference_position(std::size_t point) const {
    const int e = element_of_point[point];
    const int q = static_cast<int>(point - offsets[e]);
    Vec2 x = Vec2::Zero();
    const auto& nodes = mesh.elements[e].nodes;
    for (std::size_t a = 0; a < nodes.size(); ++a) x += geometry[e].N[q](a) * mesh.nodes[nodes[a]];
    return x;
  }

  // The nodes with the largest free residual of the last attempt (non-finite ones first).
  std::vector<ResidualNode> largest_residuals(std::size_t count) const {
    std::vector<ResidualNode> nodes;
    if (attempt_residual.size() != n_free) return nodes;
    std::vector<double> size_of;
    for (std::size_t n = 0; n < mesh.nodes.size(); ++n) {
      ResidualNode r;
      bool any_free = false;
      for (int c = 0; c < 2; ++c) {
        const int f = free_of_dof[2 * n + c];
        if (f < 0) continue;
        any_free = true;
        r.residual(c) = attempt_residual(f);
      }
      if (!any_free) continue;
      r.node = static_cast<int>(n);
      r.node_id = n < mesh.node_ids.size() ? mesh.node_ids[n] : n;
      r.position = mesh.nodes[n];
      nodes.push_back(r);
      const double size = r.residual.norm();
      size_of.push_back(std::isfinite(size) ? size : std::numeric_limits<double>::infinity());
    }
    std::vector<std::size_t> order(nodes.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    const std::size_t kept = std::min(count, order.size());
    std::partial_sort(order.begin(), order.begin() + kept, order.end(),
                      [&](std::size_t a, std::size_t b) {
                        return size_of[a] > size_of[b] || (size_of[a] == size_of[b] && a < b);
                      });
    std::vector<ResidualNode> largest;
    for (std::size_t i = 0; i < kept; ++i) largest.push_back(nodes[order[i]]);
    return largest;
  }

  DivergenceDiagnosis diagnose(const Stage& s, double nominal, double min_dt) const {
    DivergenceDiagnosis d;
    d.stage = s.name;
    d.converged_time = time;
    d.stage_time = stage_tau;
    d.converged_increments = increments;
    d.nominal_dt = nominal;
    d.min_dt = min_dt;
    d.residual_tolerance = options.residual_tolerance;
    d.cut_factor = options.cut_factor;
    d.line_search = options.line_search;
    d.next_dt = next_dt;
    d.attempts = failed_attempts;
    d.last_history = attempt_history;
    d.largest_residuals = largest_residuals(5);
    d.points = attempt_points;
    return d;
  }

  // Analysis and factorization of K as it is (a restart of NewtonStrategy::initial).
  void factorize_restored() {
    const bool eigen_metis = options.ordering == SparseOrdering::eigen_metis;
    eigen_metis ? lu_eigen_metis.analyzePattern(K) : lu.analyzePattern(K);
    analyzed = true;
    eigen_metis ? lu_eigen_metis.factorize(K) : lu.factorize(K);
    factorized = (eigen_metis ? lu_eigen_metis.info() : lu.info()) == Eigen::Success;
    if (!factorized) throw Error("restored tangent: the factorization failed");
  }

  void log(const IterationReport& ir, bool converged) const {
    if (options.on_iteration) options.on_iteration(ir);
    if (!options.log) return;
    auto& o = *options.log;
    o << "    it " << ir.iteration << "  |R| = " << ir.residual_norm
      << "  |R|/ref = " << ir.residual_norm / std::max(ir.reference_force, 1e-300);
    if (!converged) o << "  |du.R| = " << ir.energy_norm << "  step = " << ir.step;
    if (!converged && ir.accelerated) o << "  (Anderson)";
    o << (converged ? "  converged" : "") << "\n";
  }
};

StaticSolver::StaticSolver(const Mesh& mesh, Kinematics kinematics,
                           std::vector<MaterialAssignment> materials, NewtonOptions options)
    : StaticSolver(mesh, kinematics, std::move(materials), std::move(options), nullptr) {}

StaticSolver::StaticSolver(const Mesh& mesh, Kinematics kinematics,
                           std::vector<MaterialAssignment> materials, NewtonOptions options,
                           std::shared_ptr<const ElementFormulation> formulation)
    : impl_(std::make_unique<Impl>()) {
  auto& m = *impl_;
  m.mesh = mesh;
  m.kinematics = kinematics;
  m.options = options;
  m.absolute_force = absolute_force_bound(mesh, options);
  m.formulation = std::move(formulation);
  m.number_dofs();
  m.u.setZero(m.n_dof);
  m.initialize_fields();
  if (m.formulation) m.u_nodal = m.u.head(m.n_u);
  m.reaction_force.setZero(m.n_dof);
  m.offsets.push_back(0);
  for (std::size_t e = 0; e < mesh.elements.size(); ++e) {
    m.geometry.push_back(detail::element_geometry(mesh, mesh.elements[e]));
    m.offsets.push_back(m.offsets.back() + m.geometry.back().weight.size());
    for (std::size_t q = 0; q < m.geometry.back().weight.size(); ++q)
      m.element_of_point.push_back(int(e));
  }
  const std::size_t n_points = m.offsets.back();
  m.F_conv.assign(n_points, Mat2::Identity());
  m.P_conv.assign(n_points, Mat2::Zero());
  m.F_trial = m.F_conv;
  m.P_trial = m.P_conv;
  m.block_of_element.assign(mesh.elements.size(), -1);
  m.block_offset_of_element.assign(mesh.elements.size(), 0);
  for (const auto& a : materials) {
    const auto& g = mesh.group(a.group);
    if (g.dim != 2)
      throw Error(mesh.source + ": material assigned to group '" + a.group + "', which is not 2D");
    if (!a.model) throw Error("material for group '" + a.group + "' is null");
    MaterialBlock b;
    b.model = a.model;
    const int bi = static_cast<int>(m.blocks.size());
    for (int e : g.elements) {
      if (m.block_of_element[e] >= 0)
        throw Error(mesh.source + ": element " + std::to_string(mesh.elements[e].id) +
                    " has two materials");
      m.block_of_element[e] = bi;
      m.block_offset_of_element[e] = static_cast<int>(b.points.size());
      b.elements.push_back(e);
      for (std::size_t p = m.offsets[e]; p < m.offsets[e + 1]; ++p) b.points.push_back(p);
    }
    b.F.assign(b.points.size(), Mat2::Identity());
    b.P.assign(b.points.size(), Mat2::Zero());
    b.A.assign(b.points.size(), Mat4::Zero());
    b.model->initialize(b.points.size());
    m.blocks.push_back(std::move(b));
  }
  for (std::size_t e = 0; e < mesh.elements.size(); ++e)
    if (m.block_of_element[e] < 0)
      throw Error(mesh.source + ": no material for group '" +
                  mesh.groups[mesh.elements[e].material_group].name + "' (element " +
                  std::to_string(mesh.elements[e].id) + ")");
}

StaticSolver::~StaticSolver() = default;

void StaticSolver::run_stage(const Stage& stage, const IncrementCallback& on_converged) {
  auto& m = *impl_;
  const double nominal = stage.duration / stage.increments;
  const bool resume = m.resume_pending;
  m.resume_pending = false;
  if (resume && m.stage_name != stage.name)
    throw Error("stage '" + stage.name + "': the restored state was taken in stage '" +
                m.stage_name + "'");
  if (!resume) {
    m.stage_start_u = m.u;
    m.stage_tau = 0.0;
    m.next_dt = nominal;
    m.stage_cuts = 0;
    m.last_dt = 0.0;  // no predictor across stages: the loading changes
    m.path_nominal = m.path_next = 0.0;
    m.path_ending = false;
    m.stage_increments = 0;
    m.last_accepted_at_floor = false;
  }
  const PathFollowing& path = stage.path_following;
  const bool path_following = path.control != PathControl::none;
  if (path_following) {
    auto refuse = [&](const std::string& what) {
      throw Error("stage '" + stage.name + "': path_following: " + what);
    };
    if (m.options.strategy == NewtonStrategy::initial)
      refuse(
          "needs the Newton strategy full or modified (initial never reassembles the tangent, "
          "whose prescribed columns the constraint needs)");
    if (!(path.increment >= 0) || !std::isfinite(path.increment))
      refuse("increment must be >= 0 (0: from the first increment)");
    if (!(path.max_growth >= 1) || !std::isfinite(path.max_growth))
      refuse("max_growth must be >= 1");
    if (path.max_increments < 0) refuse("max_increments must be >= 0");
    if (path.control == PathControl::displacement && path.terms.empty())
      refuse("control 'displacement' needs at least one term {group, component, weight}");
  }
  m.failed_attempts.clear();
  m.stage_name = stage.name;
  m.setup_stage(stage);
  if (resume && !m.resume_tangent.empty()) {
    // NewtonStrategy::initial: the uninterrupted run reuses the matrix factorized at the stage's
    // first iteration, so the restart factorizes that same matrix (not the current tangent).
    if (m.resume_tangent.size() != static_cast<std::size_t>(m.K.nonZeros()))
      throw Error("stage '" + stage.name + "': the restored tangent does not fit the pattern");
    std::copy(m.resume_tangent.begin(), m.resume_tangent.end(), m.K.valuePtr());
    m.resume_tangent.clear();
    m.factorize_restored();
  }
  // Displacement control: the mean of each term's component over its group's nodes.
  Eigen::VectorXd term_control;
  if (path.control == PathControl::displacement) {
    term_control.setZero(m.n_dof);
    for (const auto& t : path.terms) {
      const auto& nodes = m.mesh.group(t.group).nodes;
      if (nodes.empty() || t.component < 0 || t.component > 1)
        throw Error("stage '" + stage.name + "': path_following term on group '" + t.group +
                    "': no node, or component not 0 (x) or 1 (y)");
      for (int n : nodes) term_control(2 * n + t.component) += t.weight / double(nodes.size());
    }
  }
  const int max_increments = path.max_increments > 0 ? path.max_increments : 20 * stage.increments;
  const double min_dt = nominal * m.options.min_step_fraction;
  Eigen::VectorXd w, fint, fext;
  while (m.stage_tau < stage.duration * (1 - 1e-12)) {
    // Path-controlled after the stage's first increment, until the predicted tau passes the
    // stage's end: from there at fixed tau, so that the stage ends exactly at its duration.
    bool by_path = path_following && m.path_nominal > 0 && !m.path_ending;
    double control_increment = 0.0;
    if (by_path) {
      if (path.control == PathControl::arc_length) {
        // Updated normal plane: c = the last increment's displacements, normalized.
        m.control.setZero(m.n_dof);
        m.control.head(m.n_u) = m.last_du.head(m.n_u);
        const double length = m.control.norm();
        if (length > 0) m.control /= length;
      } else {
        m.control = term_control;
      }
      const double along = m.control.dot(m.last_du);
      if (!(along > 0))
        throw Error("stage '" + stage.name +
                    "': path_following: the control quantity did not "
                    "increase over the last increment (" +
                    std::to_string(along) +
                    "); choose a control that grows under this loading, or flip its weights");
      control_increment = m.path_next;
      if (m.stage_tau + control_increment / along * m.last_dt >= stage.duration * (1 - 1e-12)) {
        m.path_ending = true;
        m.next_dt = stage.duration - m.stage_tau;
        by_path = false;
        control_increment = 0.0;
      }
    }
    const double dt = std::min(m.next_dt, stage.duration - m.stage_tau);
    IncrementReport report;
    if (m.options.log) {
      if (by_path)
        *m.options.log << "  increment " << m.increments + 1
                       << ": path-controlled (dl = " << control_increment << ")\n";
      else
        *m.options.log << "  increment " << m.increments + 1 << ": t = " << m.time + dt
                       << " (dt = " << dt << ")\n";
    }
    if (m.newton(m.stage_tau + dt, dt, w, fint, fext, report, control_increment)) {
      const double dtau = by_path ? m.attempt_tau - m.stage_tau : dt;
      m.last_du = w - m.u;
      m.last_dt = dtau;
      for (auto& b : m.blocks) b.model->commit();
      m.u = w;
      if (m.formulation) m.u_nodal = m.u.head(m.n_u);
      m.F_conv = m.F_trial;
      m.P_conv = m.P_trial;
      m.reaction_force = fint - fext;
      m.stage_tau += dtau;
      m.time += dtau;
      ++m.increments;
      ++m.stage_increments;
      report.increment = m.increments;
      report.time = m.time;
      report.dt = dtau;
      report.cuts = m.stage_cuts;
      report.path_controlled = by_path;
      report.control_increment = control_increment;
      m.stage_cuts = 0;
      m.failed_attempts.clear();
      m.last_accepted_at_floor = report.accepted_at_floor;
      // The next step size is decided before the callback, so that a state() taken there
      // continues with it.
      const bool easy = report.iterations <= m.options.easy_iterations;
      if (by_path) {
        m.path_next = easy ? std::min(path.max_growth * m.path_nominal,
                                      control_increment * m.options.grow_factor)
                           : control_increment;
      } else {
        m.next_dt = easy ? std::min(nominal, dt * m.options.grow_factor) : dt;
        if (path_following && m.path_nominal == 0) {
          // The stage's first increment sets the nominal control increment, scaled to the
          // nominal step: that of the terms, or the length of the increment (arc length).
          const double grown = path.control == PathControl::arc_length
                                   ? m.last_du.head(m.n_u).norm()
                                   : term_control.dot(m.last_du);
          m.path_nominal = path.increment > 0 ? path.increment : grown * nominal / dt;
          if (!(m.path_nominal > 0))
            throw Error("stage '" + stage.name +
                        "': path_following: the control quantity did "
                        "not increase over the first increment; choose a control that grows "
                        "under this loading, or flip its weights");
          m.path_next = m.path_nominal;
        }
      }
      if (on_converged) on_converged(report);
      if (path_following && m.stage_increments >= max_increments &&
          m.stage_tau < stage.duration * (1 - 1e-12))
        throw Error(
            "stage '" + stage.name + "': path_following: " + std::to_string(m.stage_increments) +
            " increments (max_increments) and t = " + std::to_string(m.stage_tau) + " of " +
            std::to_string(stage.duration) + ": the path does not reach the end of the loading");
    } else {
      m.failed_attempts.push_back(m.attempt_failure);
      ++m.stage_cuts;
      if (by_path) {
        m.path_next = control_increment * m.options.cut_factor;
        if (m.options.log)
          *m.options.log << "  not converged (" << to_string(m.attempt_failure.reason)
                         << "): cutting the control increment to " << m.path_next << "\n";
        if (m.path_next < m.path_nominal * m.options.min_step_fraction) {
          DivergenceDiagnosis d =
              m.diagnose(stage, m.path_nominal, m.path_nominal * m.options.min_step_fraction);
          d.next_dt = m.path_next;
          d.path_controlled = true;
          throw DivergenceError(std::move(d));
        }
        continue;
      }
      m.next_dt = dt * m.options.cut_factor;
      if (m.options.log)
        *m.options.log << "  not converged (" << to_string(m.attempt_failure.reason)
                       << "): cutting the step to " << m.next_dt << "\n";
      if (m.next_dt < min_dt) throw DivergenceError(m.diagnose(stage, nominal, min_dt));
    }
  }
  m.stage_name.clear();  // done: a state() from now on is between stages
}

SolverState StaticSolver::state() const {
  const auto& m = *impl_;
  SolverState s;
  s.time = m.time;
  s.increments = m.increments;
  s.solution = m.u;
  s.reaction_force = m.reaction_force;
  s.F = m.F_conv;
  s.P = m.P_conv;
  for (const auto& b : m.blocks) s.material_states.push_back(b.model->save_state());
  s.stage_name = m.stage_name;
  s.stage_time = m.stage_tau;
  s.next_dt = m.next_dt;
  s.cuts = m.stage_cuts;
  s.stage_start_solution = m.stage_start_u;
  if (m.last_dt != 0) {
    s.predictor_du = m.last_du;
    s.predictor_dt = m.last_dt;
  }
  s.path_nominal = m.path_nominal;
  s.path_next = m.path_next;
  s.path_ending = m.path_ending;
  s.stage_increments = m.stage_increments;
  s.last_accepted_at_floor = m.last_accepted_at_floor;
  if (m.options.strategy == NewtonStrategy::initial && m.factorized && m.K.nonZeros() > 0)
    s.factorized_tangent.assign(m.K.valuePtr(), m.K.valuePtr() + m.K.nonZeros());
  return s;
}

void StaticSolver::set_state(const SolverState& s) {
  auto& m = *impl_;
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error("restored solver state: " + what);
  };
  const std::size_t n_points = m.F_conv.size();
  require(
      s.solution.size() == m.n_dof && s.reaction_force.size() == m.n_dof,
      std::to_string(s.solution.size()) + " unknowns, the solver has " + std::to_string(m.n_dof));
  require(s.F.size() == n_points && s.P.size() == n_points,
          std::to_string(s.F.size()) + " Gauss points, the solver has " + std::to_string(n_points));
  require(s.material_states.size() == m.blocks.size(),
          std::to_string(s.material_states.size()) + " material states, the solver has " +
              std::to_string(m.blocks.size()) + " materials");
  require(s.stage_name.empty() || s.stage_start_solution.size() == m.n_dof,
          "stage start solution of the wrong size");
  require(s.predictor_dt == 0.0 || s.predictor_du.size() == m.n_dof, "predictor of the wrong size");
  require(std::isfinite(s.path_nominal) && s.path_nominal >= 0 && std::isfinite(s.path_next) &&
              s.path_next >= 0 && s.stage_increments >= 0,
          "non-finite or negative path-following increments");
  require(std::isfinite(s.time) && s.increments >= 0 && std::isfinite(s.stage_time) &&
              s.stage_time >= 0 && (s.stage_name.empty() || s.next_dt > 0) && s.cuts >= 0 &&
              s.solution.allFinite() && s.reaction_force.allFinite() &&
              std::all_of(s.F.begin(), s.F.end(), [](const Mat2& F) { return F.allFinite(); }) &&
              std::all_of(s.P.begin(), s.P.end(), [](const Mat2& P) { return P.allFinite(); }),
          "non-finite or negative time, step, solution, F or P");
  for (std::size_t b = 0; b < m.blocks.size(); ++b)
    m.blocks[b].model->load_state(s.material_states[b]);
  m.time = s.time;
  m.increments = s.increments;
  m.u = s.solution;
  if (m.formulation) m.u_nodal = m.u.head(m.n_u);
  m.reaction_force = s.reaction_force;
  m.F_conv = s.F;
  m.P_conv = s.P;
  m.F_trial = m.F_conv;
  m.P_trial = m.P_conv;
  m.stage_name = s.stage_name;
  m.stage_tau = s.stage_time;
  m.next_dt = s.next_dt;
  m.stage_cuts = s.cuts;
  m.stage_start_u = s.stage_start_solution;
  m.last_dt = s.predictor_dt;
  m.last_du = s.predictor_du;
  m.path_nominal = s.path_nominal;
  m.path_next = s.path_next;
  m.path_ending = s.path_ending;
  m.stage_increments = s.stage_increments;
  m.last_accepted_at_floor = s.last_accepted_at_floor;
  m.resume_tangent = s.factorized_tangent;
  m.resume_pending = !s.stage_name.empty();
}

const Mesh& StaticSolver::mesh() const {
  return impl_->mesh;
}
Kinematics StaticSolver::kinematics() const {
  return impl_->kinematics;
}
double StaticSolver::time() const {
  return impl_->time;
}
int StaticSolver::increments() const {
  return impl_->increments;
}
const Eigen::VectorXd& StaticSolver::displacement() const {
  return impl_->formulation ? impl_->u_nodal : impl_->u;
}

const ElementFormulation* StaticSolver::formulation() const {
  return impl_->formulation.get();
}
const Eigen::VectorXd& StaticSolver::solution() const {
  return impl_->u;
}
int StaticSolver::node_field_dof(int node, int c) const {
  const auto& m = *impl_;
  if (!m.formulation || node < 0 || node >= static_cast<int>(m.node_field_first.size()) ||
      m.node_field_first[node] < 0 || c < 0 || c >= m.formulation->node_field_size())
    return -1;
  return m.node_field_first[node] + c;
}
int StaticSolver::element_field_dof(int element, int c) const {
  const auto& m = *impl_;
  if (!m.formulation || element < 0 || element >= static_cast<int>(m.element_field_first.size()) ||
      c < 0 || c >= m.formulation->element_field_size())
    return -1;
  return m.element_field_first[element] + c;
}

void StaticSolver::set_field_values(const Eigen::VectorXd& extra) {
  auto& m = *impl_;
  if (extra.size() != m.n_dof - m.n_u)
    throw Error("set_field_values: expected " + std::to_string(m.n_dof - m.n_u) + " values, got " +
                std::to_string(extra.size()));
  m.u.tail(m.n_dof - m.n_u) = extra;
}

void StaticSolver::internal_force_and_tangent(Eigen::VectorXd& fint, Eigen::MatrixXd* K) const {
  // The blocks' work arrays are scratch space between Newton iterations: reusing them here
  // leaves the converged state (u, F_conv, P_conv, the models' converged states) untouched.
  auto& m = *impl_;
  const auto request = K ? TangentRequest::consistent : TangentRequest::none;
  for (auto& b : m.blocks) {
    std::size_t k = 0;
    for (int e : b.elements) {
      const auto& g = m.geometry[e];
      const auto& dofs = m.element_dofs(e);
      Eigen::VectorXd ue(2 * g.n_nodes);
      for (int i = 0; i < 2 * g.n_nodes; ++i) ue(i) = m.u(dofs[i]);
      for (std::size_t q = 0; q < g.weight.size(); ++q)
        b.F[k++] = detail::deformation_gradient(g, int(q), ue);
    }
    b.model->evaluate(b.F, b.P, K ? std::span<Mat4>(b.A) : std::span<Mat4>(), request);
  }
  fint.setZero(m.n_dof);
  if (K) K->setZero(m.n_dof, m.n_dof);
  for (std::size_t e = 0; e < m.mesh.elements.size(); ++e) {
    Eigen::VectorXd fe;
    Eigen::MatrixXd Ke;
    m.element_internal(int(e), m.u, K != nullptr, fe, K ? &Ke : nullptr);
    const auto& dofs = m.element_dofs(int(e));
    for (std::size_t r = 0; r < dofs.size(); ++r) {
      fint(dofs[r]) += fe(r);
      if (K)
        for (std::size_t c = 0; c < dofs.size(); ++c) (*K)(dofs[r], dofs[c]) += Ke(r, c);
    }
  }
}

Vec2 StaticSolver::reaction(const std::string& group) const {
  Vec2 r = Vec2::Zero();
  for (int n : impl_->mesh.group(group).nodes)
    r += Vec2(impl_->reaction_force(2 * n), impl_->reaction_force(2 * n + 1));
  return r;
}

Vec2 StaticSolver::mean_displacement(const std::string& group) const {
  const auto& nodes = impl_->mesh.group(group).nodes;
  Vec2 s = Vec2::Zero();
  for (int n : nodes) s += Vec2(impl_->u(2 * n), impl_->u(2 * n + 1));
  return nodes.empty() ? s : Vec2(s / double(nodes.size()));
}

const std::vector<Mat2>& StaticSolver::deformation_gradients() const {
  return impl_->F_conv;
}
const std::vector<Mat2>& StaticSolver::stresses() const {
  return impl_->P_conv;
}
const std::vector<std::size_t>& StaticSolver::point_offsets() const {
  return impl_->offsets;
}

std::vector<std::string> StaticSolver::output_names() const {
  std::vector<std::string> names;
  for (const auto& b : impl_->blocks)
    for (const auto& n : b.model->output_names())
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

std::vector<double> StaticSolver::output(const std::string& field) const {
  std::vector<double> all(impl_->offsets.back(), std::numeric_limits<double>::quiet_NaN());
  for (const auto& b : impl_->blocks) {
    const auto names = b.model->output_names();
    if (std::find(names.begin(), names.end(), field) == names.end()) continue;
    std::vector<double> v(b.points.size());
    b.model->output(field, v);
    for (std::size_t i = 0; i < v.size(); ++i) all[b.points[i]] = v[i];
  }
  return all;
}

Vec2 StaticSolver::point_position(std::size_t point) const {
  const int e = impl_->element_of_point[point];
  const int q = static_cast<int>(point - impl_->offsets[e]);
  Vec2 x = Vec2::Zero();
  const auto& nodes = impl_->mesh.elements[e].nodes;
  for (std::size_t a = 0; a < nodes.size(); ++a)
    x += impl_->geometry[e].N[q](a) * impl_->mesh.nodes[nodes[a]];
  return x;
}

}  // namespace femdem::fem
