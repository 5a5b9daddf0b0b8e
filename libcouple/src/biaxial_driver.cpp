// The in-process FEMxDEM biaxial test (docs/couple.md).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>

#include "femdem/couple/biaxial.hpp"
#include "femdem/couple/second_gradient.hpp"
#include "femdem/dem/measures.hpp"
#include "femdem/dem/preparation.hpp"
#include "femdem/dem/rev_io.hpp"
#include "femdem/fem/element.hpp"
#include "femdem/fem/mesh.hpp"
#include "femdem/fem/results.hpp"

namespace femdem::couple {

double boundary_area(const fem::Mesh& mesh, const Eigen::VectorXd& u) {
  // A = 1/2 closed integral of (x dy - y dx); every edge has the domain on its left.
  const auto gl = fem::gauss_legendre(3);
  double area = 0.0;
  for (const char* name : {"bottom", "right", "top", "left"}) {
    for (const fem::BoundaryEdge& edge : mesh.group(name).edges) {
      Eigen::VectorXd N, dN;
      for (const auto& [s, w] : gl) {
        fem::line_shape_functions(edge.type, s, N, dN);
        Eigen::Vector2d x = Eigen::Vector2d::Zero(), dx = Eigen::Vector2d::Zero();
        for (std::size_t a = 0; a < edge.nodes.size(); ++a) {
          const int node = edge.nodes[a];
          const Eigen::Vector2d p =
              mesh.nodes[node] + Eigen::Vector2d(u(2 * node), u(2 * node + 1));
          x += N(a) * p;
          dx += dN(a) * p;
        }
        area += 0.5 * w * (x.x() * dx.y() - x.y() * dx.x());
      }
    }
  }
  return area;
}

std::vector<double> reference_point_areas(const fem::Mesh& mesh) {
  std::vector<double> areas;
  Eigen::VectorXd N;
  Eigen::MatrixXd dN;
  for (const fem::Element& element : mesh.elements)
    for (const fem::QuadraturePoint& qp : fem::quadrature(element.type)) {
      fem::shape_functions(element.type, qp.xi, N, dN);
      Eigen::Matrix2d J = Eigen::Matrix2d::Zero();  // dX/dxi
      for (std::size_t a = 0; a < element.nodes.size(); ++a)
        J += mesh.nodes[element.nodes[a]] * dN.row(a);
      areas.push_back(qp.weight * J.determinant());
    }
  return areas;
}

namespace {
// Thrown out of the solver's iteration callback when a stop is requested mid-increment.
struct StopInIteration {};

// The weak zone's lower and upper sides as the node groups "weak_bottom" and "weak_top" of the
// weak_zone path control (couple_scene.cpp): the nodes on a weak cell's bottom (top) side whose
// neighbour cell below (above) is not weak. The control, mean u_y below minus mean u_y above, is
// then the zone's shortening, which grows through a snap-back of the specimen while the top's
// displacement goes back (docs/couple.md, "Path following").
void add_weak_zone_edge_groups(fem::Mesh& mesh, const BiaxialScene& scene) {
  const auto weak = [&](int ci, int cj) {
    return std::find(scene.weak_cells.begin(), scene.weak_cells.end(),
                     std::array<int, 2>{ci, cj}) != scene.weak_cells.end();
  };
  const double dx = scene.width / scene.nx, dy = scene.height / scene.ny;
  const double tolerance = 1e-9 * std::max(scene.width, scene.height);
  std::set<int> bottom, top;
  for (const auto& [ci, cj] : scene.weak_cells)
    for (int n = 0; n < static_cast<int>(mesh.nodes.size()); ++n) {
      const fem::Vec2& x = mesh.nodes[n];
      if (x.x() < ci * dx - tolerance || x.x() > (ci + 1) * dx + tolerance) continue;
      if (!weak(ci, cj - 1) && std::abs(x.y() - cj * dy) < tolerance) bottom.insert(n);
      if (!weak(ci, cj + 1) && std::abs(x.y() - (cj + 1) * dy) < tolerance) top.insert(n);
    }
  mesh.groups.push_back({"weak_bottom", 0, {bottom.begin(), bottom.end()}, {}, {}});
  mesh.groups.push_back({"weak_top", 0, {top.begin(), top.end()}, {}, {}});
}

// The rows of a CSV output up to `increment` (a restart drops what came after its checkpoint,
// and a half-written last row), rewritten atomically; then opened for appending. Returns its
// header line.
std::string reopen_csv(fem::AppendFile& out, const std::filesystem::path& path, int increment) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": missing (needed to continue the run)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  fem::write_text_atomically(path, fem::csv_rows_up_to(text, increment));
  out.open(path);
  return text.substr(0, text.find('\n'));
}

// A new CSV output: its header written whole (a failure leaves an earlier file as it was),
// then opened for appending rows.
void create_csv(fem::AppendFile& out, const std::filesystem::path& path, const char* header) {
  fem::write_text_atomically(path, header);
  out.open(path);
}
}  // namespace

BiaxialSummary run_biaxial(const BiaxialScene& scene, const std::filesystem::path& out_dir,
                           std::ostream& log_out, const Placement& placement,
                           const RunControl& control) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const Checkpoint* resume = control.resume ? &*control.resume : nullptr;
  const double wall_before = resume ? resume->wall_s : 0.0;  // a restart continues the clock
  auto wall = [&] {
    return wall_before + std::chrono::duration<double>(clock::now() - start).count();
  };
  // Ranks that only compute write nothing (rank 0 writes every file and the log).
  std::ostream null_log(nullptr);
  std::ostream& log = placement.write_outputs ? log_out : null_log;
  if (placement.write_outputs) std::filesystem::create_directories(out_dir);
  const FileExchangeOptions* files = placement.files;
  auto exchange_for = [&](const std::string& material, const std::vector<dem::RevState>& initial,
                          const RevLawOptions& law) -> std::shared_ptr<PointExchange> {
    if (files) return std::make_shared<FileExchange>(*files, material, initial, law);
    if (placement.make_exchange) return placement.make_exchange(material);
    return std::make_shared<LocalExchange>();
  };

  // 1. The REV.
  dem::RevState rev;
  std::string config_yaml;
  if (scene.rev_file) {
    rev = dem::load_rev(scene.rev_file->string(), &config_yaml);
    log << "REV: " << scene.rev_file->string() << " (" << rev.size() << " grains)\n";
  } else {
    dem::PreparationReport report;
    rev = dem::prepare_rev(scene.rev_config, &report);
    config_yaml = dem::to_yaml(scene.rev_config);
    char line[256];
    std::snprintf(
        line, sizeof line,
        "REV: prepared %d grains (seed %llu) in %.2f s: packing %.4f, z %.3f, bonds %llu\n",
        scene.rev_config.n_grains, (unsigned long long)scene.rev_config.seed, report.wall_seconds,
        report.packing_fraction, report.coordination,
        (unsigned long long)report.bonds_at_reference);
    log << line;
  }
  if (placement.write_outputs) dem::save_rev((out_dir / "rev.h5").string(), rev, config_yaml);
  // Distinct REVs: the same preparation with other seeds; Gauss point q gets seed q % k.
  std::vector<dem::RevState> revs{rev};
  for (std::size_t k = 1; k < scene.rev_seeds.size(); ++k) {
    dem::RevConfig config = scene.rev_config;
    config.seed = scene.rev_seeds[k];
    revs.push_back(dem::prepare_rev(config));
  }
  if (revs.size() > 1)
    log << "REV: " << revs.size() << " distinct REVs (seeds listed in rev.seeds), point q gets "
        << "seed q % " << revs.size() << "\n";

  // 2. Mesh and materials. REV axis 1 (the stand-alone biaxial test's axis) is the FEM's y.
  fem::RectangleSpec spec;
  spec.width = scene.width;
  spec.height = scene.height;
  spec.nx = scene.nx;
  spec.ny = scene.ny;
  spec.type = fem::ElementType::Q8;
  spec.weak_cells = scene.weak_cells;
  fem::Mesh mesh = fem::make_rectangle_mesh(spec);
  for (const fem::ControlTerm& term : scene.path_following.terms)
    if (term.group == "weak_bottom") add_weak_zone_edge_groups(mesh, scene);
  RevLawOptions law = scene.law;
  law.sigma2 = scene.sigma2;
  law.frame << 0.0, 1.0, 1.0, 0.0;
  law.threads = scene.threads;
  // The loading time step, always explicit: a restart then drives every REV with the scene's
  // step whatever step its checkpointed state carries. (Every initial REV has the base's: the
  // seeds share its configuration, and weakening keeps it.)
  law.loading_time_step = scene.time_step_scale * rev.time_step;
  // The secant tangent: before_peak starts on unless the checkpoint says it was switched off.
  bool secant_on = scene.secant_tangent == BiaxialScene::Secant::on ||
                   (scene.secant_tangent == BiaxialScene::Secant::before_peak &&
                    !(resume && resume->secant_off));
  law.secant_tangent = secant_on;
  auto domain = std::make_shared<RevMaterial>(revs, law);
  // Where the points are evaluated: here, femdem-rev processes or MPI ranks (docs/cosim.md).
  domain->set_exchange(exchange_for("domain", revs, law));
  std::vector<fem::MaterialAssignment> materials{{"domain", domain}};
  if (!scene.weak_cells.empty()) {
    std::vector<dem::RevState> weak;
    for (const dem::RevState& r : revs) weak.push_back(weakened(r, scene.weak_p_star));
    auto weak_material = std::make_shared<RevMaterial>(weak, law);
    weak_material->set_exchange(exchange_for("weak", weak, law));
    materials.push_back({"weak", weak_material});
    log << "imperfection: " << scene.weak_cells.size()
        << " element(s) with p* = " << scene.weak_p_star << "\n";
  }
  // Progress within an iteration: the materials are evaluated one after the other, so the
  // weak zone's points count after the domain's.
  if (placement.point_progress) {
    // (References only: a material holding a shared_ptr to itself would never be freed.)
    for (std::size_t m = 0; m < materials.size(); ++m)
      static_cast<RevMaterial*>(materials[m].model.get())
          ->set_point_progress([&, m](std::size_t done, std::size_t) {
            std::size_t before = 0, total = 0;
            for (std::size_t k = 0; k < materials.size(); ++k) {
              if (k < m) before += materials[k].model->size();
              total += materials[k].model->size();
            }
            placement.point_progress(before + done, total);
          });
  }
  fem::NewtonOptions newton = scene.newton;
  if (scene.log_iterations) newton.log = &log;
  // A stop requested during an increment: out of the solver at the next iteration (the solver
  // keeps the last converged state, which the checkpoint then holds).
  if (control.stop_requested)
    newton.on_iteration = [&, report = scene.newton.on_iteration](const fem::IterationReport& ir) {
      if (report) report(ir);
      if (control.stop_requested()) throw StopInIteration{};
    };
  // With regularization: second_gradient, the element carries the relaxed gradient and its
  // multiplier as extra fields (null formulation: the classical continuum, nothing allocated).
  fem::StaticSolver solver(mesh, fem::Kinematics::large, materials, newton,
                           make_regularization(scene.regularization));
  if (scene.regularization.enabled())
    log << "regularization: second gradient, D = " << scene.regularization.D << "\n";
  log << "mesh: " << scene.nx << " x " << scene.ny << " Q8, " << mesh.point_count()
      << " Gauss points (REVs); tangent " << to_string(law.tangent) << ", Newton "
      << fem::to_string(newton.strategy) << ", threads " << domain->options().threads << "\n";
  if (scene.secant_tangent != BiaxialScene::Secant::off)
    log << "secant tangent: "
        << (scene.secant_tangent == BiaxialScene::Secant::on ? "on" : "before the peak")
        << (secant_on ? "" : " (off: past the peak at the checkpoint)") << "\n";
  if (law.reuse_along > 0.0) {
    log << "reuse: a point whose F moved by at most " << law.reuse_along << " (along) and "
        << law.reuse_across << " (across) of its increment since its last evaluation keeps it";
    if (law.reuse_previous > 0.0)
      log << " (two chords: up to " << law.reuse_previous
          << " x the change since the evaluation before on the second)";
    log << "\n";
  }
  if (scene.time_step_scale != 1.0)
    log << "REV loading time step: " << scene.time_step_scale << " x the preparation's ("
        << law.loading_time_step << ")\n";

  // 3. The stage: bottom on rollers, lower-left corner fixed horizontally, top moved down,
  //    lateral follower pressure sigma2.
  fem::Stage stage;
  stage.name = "biaxial";
  stage.duration = 1.0;
  stage.increments = scene.increments;
  fem::ImposedDisplacement bottom{"bottom", {}}, corner{"corner", {}}, top{"top", {}};
  bottom.component[1].active = true;
  corner.component[0].active = true;
  top.component[1].active = true;
  top.component[1].total = -scene.axial_strain * scene.height;
  stage.displacements = {bottom, corner, top};
  stage.pressures = {{"left", scene.sigma2, scene.sigma2}, {"right", scene.sigma2, scene.sigma2}};
  stage.path_following = scene.path_following;

  // 4. Outputs (a restart keeps the rows up to its increment and appends).
  if (resume) {
    solver.set_state(resume->solver);
    log << "restart: from the checkpoint of increment " << resume->solver.increments
        << " (t = " << resume->solver.time << ")\n";
  }
  // Every row is appended whole or not at all; a failed write (a full disk) throws naming the
  // file and the cause, the file ending with its last complete row (fem::AppendFile).
  fem::AppendFile history, gauss, timing;
  // OUT/timing.csv: where each increment's wall time went (docs/couple.md, "Timing split").
  const char* timing_header =
      "increment,wall_s,increment_s,rev_s,dem_thread_s,tangent_thread_s,fem_s,io_s,evaluations,"
      "dem_steps\n";
  // accepted_at_floor (last column): 1 where the cycling policy accepted the increment at the
  // noise floor (newton.stall_accept). A run resumed from a history.csv written before the column
  // existed keeps that file's columns.
  // residual_ratio, max_residual (after it): the accepted iterate's |R| / reference and its
  // largest residual component (N per m of thickness); absent from older files likewise.
  bool floor_column = true, residual_columns = true;
  bool count_columns = true;  // timing.csv's evaluations, dem_steps
  if (placement.write_outputs && resume) {
    const std::string header =
        reopen_csv(history, out_dir / "history.csv", resume->solver.increments);
    floor_column = header.find(",accepted_at_floor") != std::string::npos;
    residual_columns = header.find(",residual_ratio") != std::string::npos;
    reopen_csv(gauss, out_dir / "gauss.csv", resume->solver.increments);
    if (std::filesystem::exists(out_dir / "timing.csv")) {
      // A timing.csv written before the evaluations / dem_steps columns keeps its columns.
      count_columns = reopen_csv(timing, out_dir / "timing.csv", resume->solver.increments)
                          .find(",evaluations") != std::string::npos;
    } else {  // a run from before timing.csv existed: its rows start here
      create_csv(timing, out_dir / "timing.csv", timing_header);
    }
  } else if (placement.write_outputs) {
    // A new run: checkpoints of an earlier run in this folder are not its own.
    std::filesystem::remove_all(out_dir / "checkpoints");
    create_csv(history, out_dir / "history.csv",
               "increment,time,eps11,q_over_s2,sigma1_over_s2,sigma1,epsv,newton_iterations,cuts,"
               "wall_s,work_macro,work_rev,hill_mandel_error,accepted_at_floor,residual_ratio,"
               "max_residual\n");
    create_csv(
        gauss, out_dir / "gauss.csv",
        "increment,eps11,element,point,x,y,sigma11,sigma22,sigma12,s1,s2,cemented_fraction\n");
    create_csv(timing, out_dir / "timing.csv", timing_header);
  }
  const double area0 = boundary_area(mesh, Eigen::VectorXd::Zero(2 * mesh.nodes.size()));
  const auto &tl = mesh.group("corner_tl").nodes, &tr = mesh.group("corner_tr").nodes;
  BiaxialSummary summary;
  if (resume) {
    summary.increments = resume->solver.increments;
    summary.peak_q_over_s2 = resume->peak_q_over_s2;
    summary.eps11_at_peak = resume->eps11_at_peak;
    summary.newton_iterations = resume->newton_iterations;
  }
  double last_wall = wall_before;
  // Hill-Mandel: the macro work of the increment, sum over Gauss points of the trapezoid
  // 1/2 (P_n + P_n+1) : (F_n+1 - F_n) dA0 (= the work of the reactions and the lateral pressure
  // for total Lagrangian elements at equilibrium), against the sum of the work done on the REV
  // cells along their own paths (docs/couple.md). Per unit thickness, physical units.
  const std::vector<double> point_areas = reference_point_areas(mesh);
  std::vector<fem::Mat2> last_F(point_areas.size(), fem::Mat2::Identity()), last_P;
  if (resume) {  // the converged state of the checkpoint's increment (as record() left it)
    last_F = solver.deformation_gradients();
    last_P = solver.stresses();
  }
  std::vector<double> last_work = solver.output("work_density");
  double work_macro_total = 0.0, work_rev_total = 0.0;
  auto record = [&](int increment, double time, int iterations, int cuts,
                    bool path_controlled = false, bool accepted_at_floor = false,
                    const fem::IterationReport* accepted = nullptr) {
    const Eigen::VectorXd& u = solver.displacement();
    const double eps11 = -solver.mean_displacement("top").y() / scene.height;
    const double top_width = scene.width + u(2 * tr[0]) - u(2 * tl[0]);
    double sigma1 = -solver.reaction("top").y() / top_width;
    if (increment == 0) {  // no reaction before the first solve: the REVs' reference stress
      sigma1 = 0.0;
      for (std::size_t q = 0; q < domain->size(); ++q) sigma1 -= domain->converged_cauchy(q)(1, 1);
      sigma1 /= static_cast<double>(domain->size());
    }
    const double q = (sigma1 - scene.sigma2) / scene.sigma2;
    const double epsv = 1.0 - boundary_area(mesh, u) / area0;
    double work_macro = 0.0, work_rev = 0.0;
    {
      const auto& Fs = solver.deformation_gradients();
      const auto& Ps = solver.stresses();
      const std::vector<double> work = solver.output("work_density");
      if (last_P.empty()) {  // the reference state: F = I, P = the REVs' Cauchy stress
        const std::vector<double> sxx = solver.output("cauchy_xx"),
                                  syy = solver.output("cauchy_yy"),
                                  sxy = solver.output("cauchy_xy");
        for (std::size_t p = 0; p < point_areas.size(); ++p)
          last_P.push_back((fem::Mat2() << sxx[p], sxy[p], sxy[p], syy[p]).finished());
      }
      for (std::size_t p = 0; p < point_areas.size() && increment > 0; ++p) {
        work_macro +=
            point_areas[p] * (0.5 * (last_P[p] + Ps[p])).cwiseProduct(Fs[p] - last_F[p]).sum();
        work_rev += point_areas[p] * (work[p] - last_work[p]);
      }
      if (increment > 0) {
        last_F = Fs;
        last_P = Ps;
        last_work = work;
      }
    }
    work_macro_total += work_macro;
    work_rev_total += work_rev;
    const double hill_mandel_error =
        increment > 0 ? (work_macro - work_rev) / std::max(std::abs(work_rev), 1e-300) : 0.0;
    const double w = wall();
    char line[512];
    const int length = std::snprintf(line, sizeof line,
                                     "%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%.3f,%.9g,%.9g,%.6g",
                                     increment, time, eps11, q, sigma1 / scene.sigma2, sigma1, epsv,
                                     iterations, cuts, w, work_macro, work_rev, hill_mandel_error);
    int tail = length + std::snprintf(line + length, sizeof line - length, "%s",
                                      floor_column ? (accepted_at_floor ? ",1" : ",0") : "");
    if (residual_columns)
      tail += std::snprintf(
          line + tail, sizeof line - tail, ",%.6g,%.6g",
          accepted ? accepted->residual_norm / std::max(accepted->reference_force, 1e-300) : 0.0,
          accepted ? accepted->max_residual : 0.0);
    std::snprintf(line + tail, sizeof line - tail, "\n");
    if (history.is_open()) history.append(line);  // one write per row
    const auto& Fs = solver.deformation_gradients();
    const auto& Ps = solver.stresses();
    const auto& offsets = solver.point_offsets();
    const std::vector<double> cemented = solver.output("cemented_fraction");
    std::string rows;
    for (std::size_t e = 0; increment > 0 && e + 1 < offsets.size(); ++e)
      for (std::size_t q = offsets[e]; q < offsets[e + 1]; ++q) {
        const Eigen::Matrix2d sigma = Ps[q] * Fs[q].transpose() / Fs[q].determinant();
        // Principal stresses, compression positive (s1 the major one).
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(-0.5 *
                                                                 (sigma + sigma.transpose()));
        const fem::Vec2 x = solver.point_position(q);
        std::snprintf(line, sizeof line,
                      "%d,%.9g,%zu,%zu,%.6g,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n", increment, eps11,
                      mesh.elements[e].id, q - offsets[e], x.x(), x.y(), sigma(1, 1), sigma(0, 0),
                      sigma(0, 1), eig.eigenvalues()(1), eig.eigenvalues()(0), cemented[q]);
        rows += line;
      }
    if (gauss.is_open()) gauss.append(rows);
    if (increment > 0) {
      std::snprintf(line, sizeof line,
                    "increment %3d  eps11 %.5f  q/s2 %8.4f  epsv %+.5f  newton %2d  cuts %d  "
                    "%.2f s (total %.1f s)%s\n",
                    increment, eps11, q, epsv, iterations, cuts, w - last_wall, w,
                    path_controlled ? "  path" : "");
      log << line << std::flush;
    }
    last_wall = w;
    summary.increments = increment;
    summary.newton_iterations += iterations;
    if (q > summary.peak_q_over_s2) {
      summary.peak_q_over_s2 = q;
      summary.eps11_at_peak = eps11;
    }
    if (secant_on && scene.secant_tangent == BiaxialScene::Secant::before_peak && increment > 0 &&
        q < (1.0 - kSecantPeakDrop) * summary.peak_q_over_s2) {
      secant_on = false;
      for (const fem::MaterialAssignment& m : materials)
        static_cast<RevMaterial*>(m.model.get())->set_secant_tangent(false);
      std::snprintf(line, sizeof line,
                    "secant tangent off from increment %d on: q/s2 %.4f is %.0f %% below the "
                    "peak %.4f\n",
                    increment + 1, q, 100.0 * kSecantPeakDrop, summary.peak_q_over_s2);
      log << line << std::flush;
    }
  };
  // The FEM fields of every increment for ParaView and Fig. 6 (deformed mesh, strain invariant):
  // out/fields/results.h5 + results.xdmf (libfem's ResultsWriter, docs/formats.md).
  std::unique_ptr<fem::ResultsWriter> fields;
  if (placement.write_outputs)
    fields = std::make_unique<fem::ResultsWriter>(out_dir / "fields", solver,
                                                  std::vector<std::string>{"top", "bottom"},
                                                  resume ? resume->solver.increments : -1);
  // A checkpoint of the last converged increment (docs/restart.md). solver.state() gathers the
  // REV states, collectively under MPI: every rank calls this, rank 0 writes.
  int checkpointed = resume ? resume->solver.increments : -1;
  auto checkpoint = [&] {
    Checkpoint c;
    c.solver = solver.state();
    c.scene_text = control.scene_text;
    c.scene_path = control.scene_path;
    c.peak_q_over_s2 = summary.peak_q_over_s2;
    c.eps11_at_peak = summary.eps11_at_peak;
    c.newton_iterations = summary.newton_iterations;
    c.secant_off = scene.secant_tangent == BiaxialScene::Secant::before_peak && !secant_on;
    c.wall_s = wall();
    if (placement.write_outputs) {
      // The rows of the checkpointed increment on disk first: a resume keeps the rows up to it.
      for (fem::AppendFile* csv : {&history, &gauss, &timing}) csv->sync();
      write_checkpoint(out_dir, c);
    }
    checkpointed = c.solver.increments;
  };
  auto interrupted = [&] {
    if (control.checkpoints && checkpointed != solver.increments()) checkpoint();
    return RunInterrupted("stopped at increment " + std::to_string(solver.increments()) +
                              (control.checkpoints ? " (checkpoint written)" : ""),
                          solver.increments());
  };
  if (!resume) record(0, 0.0, 0, 0);
  // The timing split of an increment: the REV evaluations (wall seconds of the material calls,
  // and the thread seconds of this process's points in the DEM and in the tangent), the outputs
  // and checkpoint written after it (io), and the rest (fem: assembly, linear solves, the
  // solver's bookkeeping). Summed over the materials (the weak zone has its own).
  auto rev_timing = [&] {
    RevMaterial::Timing total;
    for (const fem::MaterialAssignment& assignment : materials) {
      const auto& t = static_cast<const RevMaterial*>(assignment.model.get())->timing();
      total.evaluate_wall_s += t.evaluate_wall_s;
      total.dem_thread_s += t.dem_thread_s;
      total.tangent_thread_s += t.tangent_thread_s;
      // One evaluation of the mesh calls every material once (the weak zone has its own).
      total.evaluations = std::max(total.evaluations, t.evaluations);
      total.dem_steps += t.dem_steps;
    }
    return total;
  };
  RevMaterial::Timing last_timing = rev_timing();
  double last_row_time = wall(), checkpoint_carry_s = 0.0;
  try {
    solver.run_stage(stage, [&](const fem::IncrementReport& r) {
      const double io_start = wall();
      record(r.increment, r.time, r.iterations, r.cuts, r.path_controlled, r.accepted_at_floor,
             r.history.empty() ? nullptr : &r.history.back());
      if (fields) fields->write_increment(solver, r, true);
      // The row goes out before the checkpoint (a checkpointed increment always has its row);
      // the checkpoint's time is counted in the next row's io.
      const double row_time = wall();
      const RevMaterial::Timing now = rev_timing();
      const double rev_s = now.evaluate_wall_s - last_timing.evaluate_wall_s;
      const double io_s = row_time - io_start + checkpoint_carry_s;
      const double increment_s = row_time - last_row_time;
      char line[256];
      std::snprintf(line, sizeof line, "%d,%.3f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", r.increment,
                    row_time, increment_s, rev_s, now.dem_thread_s - last_timing.dem_thread_s,
                    now.tangent_thread_s - last_timing.tangent_thread_s, increment_s - rev_s - io_s,
                    io_s);
      std::string row = line;
      if (count_columns)
        row += ',' + std::to_string(now.evaluations - last_timing.evaluations) + ',' +
               std::to_string(now.dem_steps - last_timing.dem_steps);
      if (timing.is_open()) timing.append(row + '\n');
      last_timing = now;
      last_row_time = row_time;
      const bool stop = control.stop_requested && control.stop_requested();
      if (control.checkpoints &&
          (stop || (control.checkpoint_every > 0 && r.increment % control.checkpoint_every == 0)))
        checkpoint();
      checkpoint_carry_s = wall() - row_time;
      if (stop) throw StopInIteration{};
    });
  } catch (const StopInIteration&) {
    throw interrupted();
  } catch (const fem::DivergenceError& divergence) {
    // No convergence even with the smallest step: keep the last converged state (for a look, or
    // a restart once the scene's settings are changed) and say what went wrong where.
    if (control.checkpoints && checkpointed != solver.increments()) checkpoint();
    if (placement.write_outputs) {
      fem::write_text_atomically(out_dir / "diagnosis.txt",
                                 fem::format_diagnosis(divergence.diagnosis()));
      log << "no convergence: diagnosis in " << (out_dir / "diagnosis.txt").string()
          << (control.checkpoints ? ", the last converged increment in checkpoints/" : "") << "\n";
    }
    throw;
  }
  if (fields) fields->finish();
  for (fem::AppendFile* csv : {&history, &gauss, &timing}) csv->close();  // fsync'ed, checked

  // 5. The final REVs of the Gauss points with the lowest and the highest cemented fraction
  //    (in the band / outside it: the points of Fig. 7), for pictures of a Gauss-point REV.
  const std::vector<double> cemented = solver.output("cemented_fraction");
  const std::size_t in_band = static_cast<std::size_t>(
      std::min_element(cemented.begin(), cemented.end()) - cemented.begin());
  const std::size_t outside = static_cast<std::size_t>(
      std::max_element(cemented.begin(), cemented.end()) - cemented.begin());
  const auto& offsets = solver.point_offsets();
  for (const fem::MaterialAssignment& assignment : materials) {
    const auto* material = static_cast<const RevMaterial*>(assignment.model.get());
    const std::vector<dem::RevState> states = material->gathered_states();  // collective
    std::size_t local = 0;
    for (int e : mesh.group(assignment.group).elements)
      for (std::size_t p = offsets[e]; p < offsets[e + 1]; ++p, ++local) {
        if (!placement.write_outputs) continue;
        if (p == in_band) dem::save_rev((out_dir / "rev-in-band.h5").string(), states[local]);
        if (p == outside) dem::save_rev((out_dir / "rev-outside.h5").string(), states[local]);
      }
  }
  if (control.checkpoints) {
    if (checkpointed != solver.increments()) checkpoint();
    if (placement.write_outputs) mark_run_complete(out_dir);
  }
  if (law.reuse_along > 0.0) {
    // Over this process's run (since the restart, if any): the point evaluations reused.
    std::uint64_t reused = 0, points = 0;
    for (const fem::MaterialAssignment& assignment : materials) {
      const auto* material = static_cast<const RevMaterial*>(assignment.model.get());
      reused += material->timing().reused;
      points += material->timing().evaluations * material->size();
    }
    log << "reuse: " << reused << " of " << points << " point evaluations reused\n";
  }
  summary.wall_s = wall();
  return summary;
}

}  // namespace femdem::couple
