#include "femdem/couple/rev_material.hpp"
#include "femdem/dem/static_equilibrium.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <type_traits>
#include <stdexcept>

#include "femdem/couple/thread_pool.hpp"
#include "femdem/dem/cell_control.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/measures.hpp"

namespace femdem::couple {

TangentKind tangent_kind_from_string(const std::string& name) {
  if (name == "elastic") return TangentKind::elastic;
  if (name == "perturbation") return TangentKind::perturbation;
  if (name == "condensed") return TangentKind::condensed;
  throw std::invalid_argument("unknown tangent '" + name +
                              "' (known: elastic, perturbation, condensed)");
}
std::string to_string(TangentKind kind) {
  switch (kind) {
    case TangentKind::elastic:
      return "elastic";
    case TangentKind::perturbation:
      return "perturbation";
    case TangentKind::condensed:
      return "condensed";
  }
  return "?";
}

DriveSteps drive_steps(double change, double time_step, const RevLawOptions& options) {
  DriveSteps steps;
  // The same step count as deform_to's.
  const double duration = change / options.inertial_number;
  steps.drive = static_cast<std::uint64_t>(std::max(1.0, std::ceil(duration / time_step - 1e-9)));
  steps.relax_cap = options.max_relax_steps;
  if (options.relax_per_deform_step > 0.0)
    steps.relax_cap = std::min<std::uint64_t>(
        steps.relax_cap,
        static_cast<std::uint64_t>(options.relax_per_deform_step * double(steps.drive)));
  return steps;
}

double loading_time_step(const dem::RevState& start, const RevLawOptions& options) {
  return options.loading_time_step > 0.0 ? options.loading_time_step : start.time_step;
}

DrivePlan plan_drive(const dem::RevState& start, const Eigen::Matrix2d& F_target,
                     const RevLawOptions& options) {
  const Eigen::Matrix2d F_n = dem::deformation_gradient(start);
  // Spectral norm of the change (rotation-invariant; the largest |component| for a diagonal
  // change), so that a superposed rotation does not change the number of DEM steps.
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(F_target - F_n);
  const double change = svd.singularValues()(0);
  DrivePlan plan;
  plan.duration = change / options.inertial_number;
  plan.relax_cap = drive_steps(change, loading_time_step(start, options), options).relax_cap;
  return plan;
}

PointResponse drive_rev(dem::Rev& rev, const dem::RevState& start, const Eigen::Matrix2d& F_target,
                        const RevLawOptions& options) {
  return drive_rev(rev, start, F_target, plan_drive(start, F_target, options), options);
}

PointResponse drive_rev(dem::Rev& rev, const dem::RevState& start, const Eigen::Matrix2d& F_target,
                        const DrivePlan& plan, const RevLawOptions& options) {
  if (options.solver == RevSolver::static_equilibrium) {
    rev.set_state(start);
    dem::StaticOptions equilibrium;
    equilibrium.unbalanced_tolerance = options.static_tolerance;
    const dem::StaticReport report = dem::deform_quasi_statically(rev, F_target, equilibrium);
    PointResponse r;
    r.sigma = rev.contact_stress();
    r.drive_steps = report.crossing_steps;  // the only time steps: instabilities crossed
    return r;
  }
  const double time_step = loading_time_step(start, options);
  if (time_step != start.time_step) {
    // Only the first drive from a prepared REV takes this copy: the trial state keeps the
    // loading time step, and so does every converged state after it.
    dem::RevState restarted = start;
    restarted.time_step = time_step;
    rev.set_state(restarted);
  } else {
    rev.set_state(start);
  }
  rev.deform_to(F_target, plan.duration);
  const double deform_steps = std::max(1.0, std::ceil(plan.duration / time_step - 1e-9));
  PointResponse r;
  r.relax_steps =
      rev.relax(options.unbalanced_tolerance, options.kinetic_tolerance, plan.relax_cap);
  r.sigma = rev.contact_stress();
  r.drive_steps = static_cast<std::uint64_t>(deform_steps);
  return r;
}

// ---- state transforms ------------------------------------------------------------------------

dem::RevState weakened(const dem::RevState& state, double p_star, std::uint64_t max_steps) {
  dem::Rev rev(state);
  dem::ContactMaterial material = state.material;
  material.cohesion_force = p_star;
  rev.set_material(material);
  dem::CellControl hold = dem::CellControl::isotropic_stress(1.0, 1e-4);
  hold.servo_periods = 0.3;
  std::uint64_t steps = 0;
  for (;;) {
    const double error = (rev.contact_stress() + Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff();
    if (error < 2e-3 && rev.unbalanced_force_ratio() < 2e-3 &&
        rev.kinetic_energy() <= 1e-5 * rev.elastic_energy())
      break;
    if (steps >= max_steps) {
      std::ostringstream msg;
      msg << "weakened REV (p* = " << p_star << ") did not settle at sigma = -sigma2 I in " << steps
          << " steps (stress error " << error << ")";
      throw dem::DemError(msg.str());
    }
    rev.advance(hold, 200);
    steps += 200;
  }
  dem::RevState out = rev.state();
  out.h_reference = out.h;
  out.remap = Eigen::Matrix2i::Identity();
  out.velocity_gradient.setZero();
  out.controller = dem::ControllerMemory{};
  rev.set_state(out);
  rev.reset_energy_ledger();
  return rev.state();
}

// ---- serialization -----------------------------------------------------------------------------

namespace {
constexpr double kMagic = 20260607.0;  // format tag of a serialized RevState

// Writes the serialized form of a state value by value through `sink(double)`: one definition of
// the layout for appending to a vector, for measuring its length and for writing into a slice of
// a preallocated buffer (the co-simulation's responses, filled by several threads).
template <class Sink>
void put(Sink& sink, const Eigen::Matrix2d& m) {
  sink(m(0, 0)), sink(m(0, 1)), sink(m(1, 0)), sink(m(1, 1));
}
template <class Sink>
void put(Sink& sink, const Eigen::Matrix2i& m) {
  sink(double(m(0, 0))), sink(double(m(0, 1))), sink(double(m(1, 0))), sink(double(m(1, 1)));
}
template <class Sink, class V>
void put_vec(Sink& sink, const V& v) {
  sink(static_cast<double>(v.size()));
  for (auto x : v) sink(static_cast<double>(x));
}

// Reads what append_state wrote. The data may come from a file (co-simulation responses), so
// every count and integer is checked before it is used.
struct Reader {
  std::span<const double> d;
  std::size_t& o;
  double next() {
    if (o >= d.size()) throw std::runtime_error("RevMaterial state: truncated data");
    return d[o++];
  }
  double integer(double lo, double hi) {
    const double v = next();
    if (!(v >= lo && v <= hi) || v != std::floor(v))
      throw std::runtime_error("RevMaterial state: corrupt data (an integer out of range)");
    return v;
  }
  Eigen::Matrix2d m2() {
    Eigen::Matrix2d m;
    m(0, 0) = next();
    m(0, 1) = next();
    m(1, 0) = next();
    m(1, 1) = next();
    return m;
  }
  Eigen::Matrix2i m2i() {
    Eigen::Matrix2i m;
    m(0, 0) = int(integer(-1e9, 1e9));
    m(0, 1) = int(integer(-1e9, 1e9));
    m(1, 0) = int(integer(-1e9, 1e9));
    m(1, 1) = int(integer(-1e9, 1e9));
    return m;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = static_cast<std::size_t>(integer(0, double(d.size() - std::min(o, d.size()))));
    std::vector<T> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      if constexpr (std::is_integral_v<T>)
        v[i] = static_cast<T>(integer(0, double(std::numeric_limits<T>::max())));
      else
        v[i] = static_cast<T>(d[o++]);
    }
    return v;
  }
};
}  // namespace

namespace {
template <class Sink>
void serialize_state(const dem::RevState& s, Sink& out) {
  out(kMagic);
  put_vec(out, s.radius);
  put_vec(out, s.sx);
  put_vec(out, s.sy);
  put_vec(out, s.vx);
  put_vec(out, s.vy);
  put_vec(out, s.omega);
  put(out, s.h);
  put(out, s.h_reference);
  put(out, s.remap);
  put(out, s.velocity_gradient);
  put_vec(out, s.pair_first);
  put_vec(out, s.pair_second);
  put_vec(out, s.tangential_force);
  put_vec(out, s.pair_flags);
  put_vec(out, s.build_sx);
  put_vec(out, s.build_sy);
  put(out, s.build_h);
  const dem::ContactMaterial& m = s.material;
  for (double x :
       {m.normal_stiffness, m.tangential_stiffness, m.friction, m.cohesion_force, m.damping_ratio,
        s.time_step, s.skin, s.time, double(s.steps), double(s.list_builds), double(s.remaps),
        double(s.cemented_at_reference), double(s.broken_by_sliding), double(s.broken_by_opening)})
    out(x);
  const dem::EnergyLedger& e = s.energy;
  for (double x : {e.work_on_cell, e.friction_dissipated, e.damping_dissipated, e.breakage_released,
                   e.initial_kinetic, e.initial_potential})
    out(x);
  for (int i = 0; i < 3; ++i) out(s.controller.integral(i));
}
}  // namespace

void append_state(const dem::RevState& s, std::vector<double>& out) {
  // No reserve here: callers append hundreds of states to one vector (save_state, MPI), and an
  // exact reserve per state would reallocate and copy the whole vector every time.
  auto sink = [&out](double x) { out.push_back(x); };
  serialize_state(s, sink);
}

std::size_t serialized_state_size(const dem::RevState& s) {
  std::size_t n = 0;
  auto sink = [&n](double) { ++n; };
  serialize_state(s, sink);
  return n;
}

void write_state(const dem::RevState& s, std::span<double> out) {
  std::size_t n = 0;
  auto sink = [&](double x) {
    if (n >= out.size()) throw std::logic_error("write_state: the slice is too short");
    out[n++] = x;
  };
  serialize_state(s, sink);
  if (n != out.size()) throw std::logic_error("write_state: the slice is too long");
}

dem::RevState read_state(std::span<const double> data, std::size_t& offset) {
  Reader r{data, offset};
  if (r.next() != kMagic) throw std::runtime_error("RevMaterial state: not a serialized REV state");
  dem::RevState s;
  s.radius = r.vec<double>();
  s.sx = r.vec<double>();
  s.sy = r.vec<double>();
  s.vx = r.vec<double>();
  s.vy = r.vec<double>();
  s.omega = r.vec<double>();
  s.h = r.m2();
  s.h_reference = r.m2();
  s.remap = r.m2i();
  s.velocity_gradient = r.m2();
  s.pair_first = r.vec<std::uint32_t>();
  s.pair_second = r.vec<std::uint32_t>();
  s.tangential_force = r.vec<double>();
  s.pair_flags = r.vec<std::uint8_t>();
  s.build_sx = r.vec<double>();
  s.build_sy = r.vec<double>();
  s.build_h = r.m2();
  dem::ContactMaterial& m = s.material;
  m.normal_stiffness = r.next();
  m.tangential_stiffness = r.next();
  m.friction = r.next();
  m.cohesion_force = r.next();
  m.damping_ratio = r.next();
  s.time_step = r.next();
  s.skin = r.next();
  s.time = r.next();
  s.steps = std::uint64_t(r.integer(0, 9e18));
  s.list_builds = std::uint64_t(r.integer(0, 9e18));
  s.remaps = std::uint64_t(r.integer(0, 9e18));
  s.cemented_at_reference = std::uint64_t(r.integer(0, 9e18));
  s.broken_by_sliding = std::uint64_t(r.integer(0, 9e18));
  s.broken_by_opening = std::uint64_t(r.integer(0, 9e18));
  dem::EnergyLedger& e = s.energy;
  e.work_on_cell = r.next();
  e.friction_dissipated = r.next();
  e.damping_dissipated = r.next();
  e.breakage_released = r.next();
  e.initial_kinetic = r.next();
  e.initial_potential = r.next();
  s.controller.integral(0) = r.next();
  s.controller.integral(1) = r.next();
  s.controller.integral(2) = r.next();
  // Consistency of what was read (the data may come from a file).
  const std::size_t n = s.radius.size();
  const bool sizes = s.sx.size() == n && s.sy.size() == n && s.vx.size() == n && s.vy.size() == n &&
                     s.omega.size() == n && s.pair_second.size() == s.pair_first.size() &&
                     s.tangential_force.size() == s.pair_first.size() &&
                     s.pair_flags.size() == s.pair_first.size();
  if (!sizes) throw std::runtime_error("RevMaterial state: corrupt data (array sizes differ)");
  for (std::size_t k = 0; k < s.pair_first.size(); ++k)
    if (s.pair_first[k] >= n || s.pair_second[k] >= n)
      throw std::runtime_error("RevMaterial state: corrupt data (a contact names no grain)");
  if (!s.h.allFinite() || !(std::abs(s.h.determinant()) > 0.0) || !(s.time_step > 0.0))
    throw std::runtime_error("RevMaterial state: corrupt data (cell or time step)");
  return s;
}

// ---- the material
// --------------------------------------------------------------------------------

RevMaterial::RevMaterial(std::vector<dem::RevState> seeds, RevLawOptions options)
    : seeds_(std::move(seeds)), options_(options) {
  if (seeds_.empty()) throw std::invalid_argument("RevMaterial: no REV state given");
  if (!(options_.inertial_number > 0.0))
    throw std::invalid_argument("RevMaterial: inertial number must be > 0");
  if (!(options_.sigma2 > 0.0)) throw std::invalid_argument("RevMaterial: sigma2 must be > 0");
  if (!(options_.loading_time_step >= 0.0 && std::isfinite(options_.loading_time_step)))
    throw std::invalid_argument(
        "RevMaterial: loading_time_step must be >= 0 and finite (0: each REV's own)");
  const Eigen::Matrix2d qqt = options_.frame * options_.frame.transpose();
  if (!qqt.isApprox(Eigen::Matrix2d::Identity(), 1e-12))
    throw std::invalid_argument("RevMaterial: frame must be orthogonal");
  pool_ = std::make_unique<ThreadPool>(options_.threads);
  exchange_ = std::make_shared<LocalExchange>();
}

RevMaterial::~RevMaterial() = default;

void RevMaterial::set_threads(int threads) {
  options_.threads = threads;
  pool_ = std::make_unique<ThreadPool>(threads);
}

void RevMaterial::set_weak_points(std::set<std::size_t> weak_points, dem::RevState weak_state) {
  weak_points_ = std::move(weak_points);
  weak_state_ = std::move(weak_state);
}

// Stress, cemented fraction and coordination of every converged state (after initialize or
// load_state), and the trial copies of them.
void RevMaterial::derive_converged_outputs() {
  const std::size_t n = converged_.size();
  // Gauss points need the stress, not the per-contact dissipation ledger (the cell work, for
  // Hill-Mandel, is always kept); the serialized states do not carry the flag either.
  for (dem::RevState& state : converged_) state.track_energy = false;
  trial_ = converged_;
  converged_sigma_.assign(n, Eigen::Matrix2d::Zero());
  converged_cemented_.assign(n, 0.0);
  converged_z_.assign(n, 0.0);
  converged_work_.assign(n, 0.0);
  converged_F_.assign(n, Eigen::Matrix2d::Identity());
  converged_P_.assign(n, Eigen::Matrix2d::Zero());
  pool_->parallel_for(n, [&](std::size_t q) {
    dem::Rev rev(converged_[q]);
    const dem::RevMeasures m = dem::measure(rev);
    converged_sigma_[q] =
        options_.sigma2 * options_.frame.transpose() * rev.contact_stress() * options_.frame;
    converged_cemented_[q] = m.cemented_fraction;
    converged_z_[q] = m.coordination;
    converged_work_[q] = work_density(converged_[q], options_.sigma2);
    converged_F_[q] =
        options_.frame.transpose() * dem::deformation_gradient(converged_[q]) * options_.frame;
    converged_P_[q] = first_piola(converged_sigma_[q], converged_F_[q]);
  });
  trial_F_ = converged_F_;
  trial_results_.clear();
  reusable_.assign(n, 0);
  has_previous_.assign(has_previous_.size(), 0);
}

void RevMaterial::initialize(std::size_t n) {
  converged_.clear();
  converged_.reserve(n);
  for (std::size_t q = 0; q < n; ++q)
    converged_.push_back(weak_points_.count(q) ? weak_state_ : seeds_[q % seeds_.size()]);
  derive_converged_outputs();
}

PointResult evaluate_rev_point(const dem::RevState& converged, const fem::Mat2& F, bool tangent,
                               const RevLawOptions& options, dem::RevState* trial_out) {
  PointResult result;
  const Eigen::Matrix2d& Q = options.frame;
  const double s2 = options.sigma2;
  if (!F.allFinite() || !(F.determinant() > 0.0)) {
    result.failure = "det F <= 0 or non-finite F";
    return result;
  }
  if ((Q * F * Q.transpose() - dem::deformation_gradient(converged)).cwiseAbs().maxCoeff() >
      options.max_increment) {
    result.failure = "trial F too far from the converged F (more than law max_increment)";
    return result;
  }
  using clock = std::chrono::steady_clock;
  const auto started = clock::now();
  auto seconds_since = [](clock::time_point t) {
    return std::chrono::duration<double>(clock::now() - t).count();
  };
  try {
    dem::Rev rev(converged);
    const PointResponse r = drive_rev(rev, converged, Q * F * Q.transpose(), options);
    result.sigma = s2 * Q.transpose() * r.sigma * Q;
    result.P = first_piola(result.sigma, F);
    result.relax_steps = r.relax_steps;
    result.dem_steps = r.relax_steps + r.drive_steps;
    const dem::RevMeasures m = dem::measure(rev);
    result.cemented_fraction = m.cemented_fraction;
    result.coordination = m.coordination;
    result.work_density = work_density(rev.state(), s2);
    if (trial_out) *trial_out = rev.state();
    if (!result.P.allFinite()) {
      result.failure = "non-finite stress";
      return result;
    }
    result.dem_seconds = seconds_since(started);
    if (!tangent) return result;
    if (options.tangent != TangentKind::perturbation) {
      const auto tangent_started = clock::now();
      const Eigen::Matrix4d c_rev = options.tangent == TangentKind::elastic
                                        ? contact_spatial_tangent(rev)
                                        : condensed_spatial_tangent(rev);
      const Eigen::Matrix4d c = s2 * rotate4(c_rev, Q.transpose());
      result.A = spatial_to_material_tangent(c, result.sigma, F);
      result.tangent_seconds = seconds_since(tangent_started);
    } else {
      const double h = options.perturbation;
      // Every probe follows the trial's plan (deformation duration, relaxation cap): the
      // relaxation left unfinished depends on the path length, so probes with their own plans
      // (their change differs from the trial's by h) differentiate the path length too, which at
      // small increments swamps the dependence on F (docs/couple.md). A trial that barely moves
      // gets the plan of a change h.
      const Eigen::Matrix2d F_frame = Q * F * Q.transpose();
      DrivePlan plan = plan_drive(converged, F_frame, options);
      const DrivePlan plan_h = plan_drive(
          converged, dem::deformation_gradient(converged) + h * Eigen::Matrix2d::Identity(),
          options);
      dem::Rev probe(converged);
      Eigen::Matrix2d P_base = result.P;
      if (plan.duration < plan_h.duration) {
        // The trial again with the longer plan, so that the differences share their base.
        plan = plan_h;
        const PointResponse base = drive_rev(probe, converged, F_frame, plan, options);
        result.dem_steps += base.relax_steps + base.drive_steps;
        P_base = first_piola(s2 * Q.transpose() * base.sigma * Q, F);
      }
      for (int k = 0; k < 2; ++k)
        for (int L = 0; L < 2; ++L) {
          Eigen::Matrix2d Fp = F;
          Fp(k, L) += h;
          const PointResponse rp =
              drive_rev(probe, converged, Q * Fp * Q.transpose(), plan, options);
          result.dem_steps += rp.relax_steps + rp.drive_steps;
          const Eigen::Matrix2d Pp = first_piola(s2 * Q.transpose() * rp.sigma * Q, Fp);
          const Eigen::Matrix2d dP = (Pp - P_base) / h;
          for (int i = 0; i < 2; ++i)
            for (int J = 0; J < 2; ++J) result.A(2 * i + J, 2 * k + L) = dP(i, J);
        }
      result.dem_seconds = seconds_since(started);  // the probes are DEM runs
    }
    if (!result.A.allFinite()) result.failure = "non-finite tangent";
  } catch (const std::exception& e) {
    result.failure = e.what();
  }
  return result;
}

namespace {
// Mat4 row 2i+J holds P_iJ, column 2k+L F_kL: the row-major flattening of the 2x2 matrices.
Eigen::Vector4d flat(const Eigen::Matrix2d& m) {
  return Eigen::Vector4d(m(0, 0), m(0, 1), m(1, 0), m(1, 1));
}
}  // namespace

Eigen::Matrix4d secant_corrected_tangent(const Eigen::Matrix4d& A, const Eigen::Matrix2d& s,
                                         const Eigen::Matrix2d& y) {
  const Eigen::Vector4d sv = flat(s), yv = flat(y);
  const double ss = sv.squaredNorm();
  if (!(std::sqrt(ss) >= kSecantMinChange)) return A;
  const Eigen::Vector4d As = A * sv;
  // Only a stiffening response: a point softening along s (in a band after the peak) has a
  // secant made of relaxation noise, and the update there made Newton slower (measured:
  // docs/benchmarks.md, "The secant tangent").
  if (!(sv.dot(As) > 0.0) || !(sv.dot(yv) > 0.0)) return A;
  return A + (yv - As) * sv.transpose() / ss;
}

double work_density(const dem::RevState& state, double sigma2) {
  return sigma2 * state.energy.work_on_cell / std::abs(state.h_reference.determinant());
}

void RevMaterial::set_exchange(std::shared_ptr<PointExchange> exchange) {
  if (!exchange) throw std::invalid_argument("RevMaterial: null exchange");
  exchange_ = std::move(exchange);
}

bool reuse_allowed(const Eigen::Matrix2d& s, const Eigen::Matrix2d& d, double along,
                   double across) {
  const double ss = s.squaredNorm();
  if (!(ss > 0.0)) return d.isZero(0.0);
  const double along_d = s.cwiseProduct(d).sum() / ss;  // d's part along s, in units of s
  return std::abs(along_d) <= along && (d - along_d * s).norm() <= across * std::sqrt(ss);
}

// Along s the point's own chord y per unit of s (a hardening or softening point keeps its
// measured slope), across s the tangent. With the tangent alone (the elastic one: the contacts'
// stiffness, several times the REV's response in plastic flow) the reused points were too stiff
// (2 x 4 Q8, changes up to 0.1 |s| reused: the peak 8 % high, 3.5 % with the chord); across s it
// stays, which is why reuse_across must be small (docs/benchmarks.md, "Reusing a point's
// evaluation").
Eigen::Matrix2d reused_response(const Eigen::Matrix2d& P_e, const Eigen::Matrix4d& A,
                                const Eigen::Matrix2d& s, const Eigen::Matrix2d& y,
                                const Eigen::Matrix2d& d) {
  const Eigen::Vector4d sv = flat(s), yv = flat(y), dv = flat(d);
  const double ss = sv.squaredNorm();
  Eigen::Vector4d change;
  if (std::sqrt(ss) >= kSecantMinChange) {
    const double along = sv.dot(dv) / ss;
    change = along * yv + A * (dv - along * sv);
  } else {
    change = A * dv;
  }
  Eigen::Matrix2d P = P_e;
  P(0, 0) += change(0), P(0, 1) += change(1), P(1, 0) += change(2), P(1, 1) += change(3);
  return P;
}

ChordSplit split_on_chords(const ReuseChords& chords, const Eigen::Matrix2d& d) {
  const Eigen::Vector4d sv = flat(chords.s), tv = flat(chords.t), dv = flat(d);
  ChordSplit split;
  const double ss = sv.squaredNorm();
  Eigen::Vector4d rest = dv;
  if (ss > 0.0) {
    split.along = sv.dot(dv) / ss;
    rest -= split.along * sv;
    const Eigen::Vector4d t_across = tv - (sv.dot(tv) / ss) * sv;
    const double tt = t_across.squaredNorm();
    if (std::sqrt(tt) >= kSecantMinChange) {
      split.beside = t_across.dot(rest) / tt;
      rest -= split.beside * t_across;
    }
  }
  split.rest << rest(0), rest(1), rest(2), rest(3);
  return split;
}

bool reuse_allowed(const ReuseChords& chords, const Eigen::Matrix2d& d, double along_limit,
                   double across_limit, double previous_limit) {
  if (!(chords.s.squaredNorm() > 0.0)) return d.isZero(0.0);
  const ChordSplit split = split_on_chords(chords, d);
  return std::abs(split.along) <= along_limit && std::abs(split.beside) <= previous_limit &&
         split.rest.norm() <= across_limit * chords.s.norm();
}

Eigen::Matrix2d reused_response(const Eigen::Matrix2d& P_e, const Eigen::Matrix4d& A,
                                const ReuseChords& chords, const Eigen::Matrix2d& d) {
  if (!(chords.s.norm() >= kSecantMinChange)) return reused_response(P_e, A, chords.s, chords.y, d);
  const ChordSplit split = split_on_chords(chords, d);
  const double c = flat(chords.s).dot(flat(chords.t)) / chords.s.squaredNorm();
  const Eigen::Vector4d change = split.along * flat(chords.y) +
                                 split.beside * (flat(chords.z) - c * flat(chords.y)) +
                                 A * flat(split.rest);
  Eigen::Matrix2d P = P_e;
  P(0, 0) += change(0), P(0, 1) += change(1), P(1, 0) += change(2), P(1, 1) += change(3);
  return P;
}

void RevMaterial::evaluate(std::span<const fem::Mat2> F_trial, std::span<fem::Mat2> P,
                           std::span<fem::Mat4> A, fem::TangentRequest tangent) {
  const std::size_t n = converged_.size();
  if (F_trial.size() != n || P.size() != n)
    throw fem::Error("RevMaterial: evaluate() with " + std::to_string(F_trial.size()) +
                     " points, initialized with " + std::to_string(n));
  const bool want_tangent = tangent == fem::TangentRequest::consistent;
  if (want_tangent && A.size() != n) throw fem::Error("RevMaterial: tangent span of wrong size");
  const auto started = std::chrono::steady_clock::now();
  // 0. Reuse (reuse_along / reuse_across): a point whose trial F is close enough to the F it was
  // last evaluated at, from the same converged state, keeps that evaluation. Every process
  // decides alike from the same numbers, and the exchange is given the point's last F (a remote
  // evaluator recomputes exactly that result), so the numbers never depend on where the points
  // are evaluated.
  std::vector<char> reuse(n, 0);
  std::vector<fem::Mat2> F_evaluated(F_trial.begin(), F_trial.end());
  last_reused_ = 0;
  const bool two_chords = options_.reuse_previous > 0.0;
  if (two_chords && has_previous_.size() != n) {
    has_previous_.assign(n, 0);
    previous_F_.resize(n);
    previous_P_.resize(n);
  }
  auto chords_of = [&](std::size_t q) {
    const Eigen::Matrix2d& P_e = trial_results_[q].P;
    return ReuseChords{trial_F_[q] - converged_F_[q], P_e - converged_P_[q],
                       trial_F_[q] - previous_F_[q], P_e - previous_P_[q]};
  };
  if (options_.reuse_along > 0.0 && want_tangent)
    for (std::size_t q = 0; q < n; ++q) {
      if (!reusable_[q]) continue;
      const bool allowed =
          two_chords && has_previous_[q]
              ? reuse_allowed(chords_of(q), F_trial[q] - trial_F_[q], options_.reuse_along,
                              options_.reuse_across, options_.reuse_previous)
              : reuse_allowed(trial_F_[q] - converged_F_[q], F_trial[q] - trial_F_[q],
                              options_.reuse_along, options_.reuse_across);
      if (allowed) {
        reuse[q] = 1;
        F_evaluated[q] = trial_F_[q];
        ++last_reused_;
      }
    }
  // 1. The points owned here, on the thread pool; 2. the others through the exchange.
  const std::vector<std::size_t> mine = exchange_->owned(n);
  if (trial_results_.size() != n) trial_results_.assign(n, PointResult{});
  for (std::size_t q = 0; q < n; ++q)
    if (!reuse[q]) {
      if (two_chords) {  // its last evaluation becomes the one before
        has_previous_[q] = reusable_[q];
        if (reusable_[q]) previous_F_[q] = trial_F_[q], previous_P_[q] = trial_results_[q].P;
      }
      trial_results_[q] = PointResult{};
      reusable_[q] = 0;  // until its new result is in (an exception on the way leaves it out)
    }
  std::mutex progress_mutex;
  std::size_t done = 0;
  pool_->parallel_for(mine.size(), [&](std::size_t k) {
    const std::size_t q = mine[k];
    if (!reuse[q])
      trial_results_[q] =
          evaluate_rev_point(converged_[q], F_trial[q], want_tangent, options_, &trial_[q]);
    if (point_progress_) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      point_progress_(++done, mine.size());
    }
  });
  exchange_->share(F_evaluated, want_tangent, trial_results_);
  timing_.evaluate_wall_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (std::size_t q : mine)
    if (!reuse[q]) {
      timing_.dem_thread_s += trial_results_[q].dem_seconds;
      timing_.tangent_thread_s += trial_results_[q].tangent_seconds;
    }
  ++evaluations_;
  ++timing_.evaluations;
  timing_.reused += last_reused_;
  for (std::size_t q = 0; q < n; ++q)
    if (!reuse[q]) timing_.dem_steps += trial_results_[q].dem_steps;
  last_relax_steps_ = 0;
  std::size_t capped = 0;
  const bool secant = want_tangent && options_.secant_tangent;
  for (std::size_t q = 0; q < n; ++q) {
    const PointResult& r = trial_results_[q];
    P[q] = r.P;
    if (reuse[q])
      P[q] = two_chords && has_previous_[q]
                 ? reused_response(r.P, r.A, chords_of(q), F_trial[q] - F_evaluated[q])
                 : reused_response(r.P, r.A, F_evaluated[q] - converged_F_[q],
                                   r.P - converged_P_[q], F_trial[q] - F_evaluated[q]);
    trial_F_[q] = F_evaluated[q];
    // Reusable by the next evaluate() only with a tangent to linearize with.
    reusable_[q] = want_tangent && r.failure.empty() ? 1 : 0;
    if (secant)
      A[q] = secant_corrected_tangent(r.A, trial_F_[q] - converged_F_[q], r.P - converged_P_[q]);
    else if (want_tangent)
      A[q] = r.A;
    if (reuse[q]) continue;  // (its relaxation was counted when it was evaluated)
    last_relax_steps_ += r.relax_steps;
    capped += r.relax_steps >= options_.max_relax_steps ? 1 : 0;
  }
  if (std::getenv("FEMDEM_COUPLE_VERBOSE") && want_tangent && n > 0)
    std::fprintf(stderr, "    [rev] A(point 0) diagonal / sigma2: %g %g %g %g\n",
                 A[0](0, 0) / options_.sigma2, A[0](1, 1) / options_.sigma2,
                 A[0](2, 2) / options_.sigma2, A[0](3, 3) / options_.sigma2);
  if (std::getenv("FEMDEM_COUPLE_VERBOSE"))
    std::fprintf(stderr,
                 "    [rev] evaluate %zu: %zu points, tangent %d, relax steps %llu (mean %.0f), "
                 "%zu at the cap\n",
                 evaluations_, n, int(want_tangent), (unsigned long long)last_relax_steps_,
                 double(last_relax_steps_) / double(std::max<std::size_t>(n, 1)), capped);
  for (std::size_t q = 0; q < n; ++q)
    if (!trial_results_[q].failure.empty())
      throw fem::EvaluationFailure("REV at Gauss point " + std::to_string(q) + ": " +
                                   trial_results_[q].failure);
}

std::vector<fem::PointNote> RevMaterial::trial_notes() const {
  std::vector<fem::PointNote> notes;
  for (std::size_t q = 0; q < trial_results_.size(); ++q) {
    const PointResult& r = trial_results_[q];
    if (!r.failure.empty()) {
      notes.push_back({q, "REV failed: " + r.failure});
      continue;
    }
    std::string note;
    // Only the max_relax_steps cap: the relax_per_deform_step cap is reached by design at small
    // increments.
    if (options_.max_relax_steps > 0 && r.relax_steps >= options_.max_relax_steps)
      note = "relaxation not settled: " + std::to_string(r.relax_steps) +
             " steps, the cap max_relax_steps = " + std::to_string(options_.max_relax_steps);
    // Fewer than 2 contacts per grain cannot carry a stress: the REV has come apart (a gas).
    if (std::isfinite(r.coordination) && r.coordination < 2.0) {
      char text[96];
      std::snprintf(text, sizeof text, "contact network lost (coordination %.2f)", r.coordination);
      note += (note.empty() ? "" : "; ") + std::string(text);
    }
    if (!note.empty()) notes.push_back({q, std::move(note)});
  }
  return notes;
}

void RevMaterial::commit() {
  // Only owned points have a trial state here; the others live where they were evaluated.
  for (std::size_t q : exchange_->owned(converged_.size())) converged_[q] = trial_[q];
  for (std::size_t q = 0; q < trial_results_.size(); ++q) {
    converged_sigma_[q] = trial_results_[q].sigma;
    converged_cemented_[q] = trial_results_[q].cemented_fraction;
    converged_z_[q] = trial_results_[q].coordination;
    converged_work_[q] = trial_results_[q].work_density;
    converged_F_[q] = trial_F_[q];
    converged_P_[q] = trial_results_[q].P;
  }
  reusable_.assign(converged_.size(), 0);  // evaluations from the previous converged state
  has_previous_.assign(has_previous_.size(), 0);
  exchange_->committed(converged_);
}

std::vector<dem::RevState> RevMaterial::gathered_states() const {
  std::vector<dem::RevState> all = converged_;
  exchange_->gather_states(all);
  return all;
}

std::vector<double> RevMaterial::save_state() const {
  const std::vector<dem::RevState> all = gathered_states();
  std::vector<double> out;
  out.push_back(static_cast<double>(all.size()));
  for (const auto& s : all) append_state(s, out);
  // Then the FEM-frame F and P of every converged state, as the solver gave and got them (the
  // secant tangent's starting point): F recomputed from a state's cell, h h0^-1, differs from
  // the solver's F in the last bits, and a restart must continue bit for bit.
  for (std::size_t q = 0; q < all.size(); ++q)
    for (const Eigen::Matrix2d* m : {&converged_F_[q], &converged_P_[q]})
      for (int k = 0; k < 4; ++k) out.push_back((*m)(k / 2, k % 2));
  return out;
}

void RevMaterial::load_state(std::span<const double> data) {
  std::size_t o = 0;
  if (data.empty()) throw std::runtime_error("RevMaterial state: empty data");
  // The count comes from a file (a checkpoint): checked before it is converted.
  if (!(data[0] == static_cast<double>(converged_.size())))
    throw std::runtime_error("RevMaterial state: " + std::to_string(data[0]) +
                             " points, the material has " + std::to_string(converged_.size()));
  const auto n = static_cast<std::size_t>(data[o++]);
  std::vector<dem::RevState> states;
  states.reserve(n);
  for (std::size_t q = 0; q < n; ++q) states.push_back(read_state(data, o));
  // The converged F and P follow (8 numbers a point), or nothing: a checkpoint written before
  // they were saved, whose F and P are then derived from the states.
  const std::size_t rest = data.size() - o;
  if (rest != 0 && rest != 8 * n)
    throw std::runtime_error("RevMaterial state: " + std::to_string(rest) +
                             " numbers after the REV states, expected 0 or 8 per point (" +
                             std::to_string(8 * n) + ")");
  // Re-derive the converged outputs from the loaded states.
  converged_ = std::move(states);
  trial_ = converged_;
  derive_converged_outputs();
  if (rest != 0) {
    for (std::size_t q = 0; q < n; ++q)
      for (Eigen::Matrix2d* m : {&converged_F_[q], &converged_P_[q]})
        for (int k = 0; k < 4; ++k) (*m)(k / 2, k % 2) = data[o++];
    trial_F_ = converged_F_;
  }
  if (exchange_) exchange_->restored(converged_);
}

std::vector<std::string> RevMaterial::output_names() const {
  return {"cemented_fraction", "coordination", "work_density",
          "cauchy_xx",         "cauchy_yy",    "cauchy_xy"};
}

void RevMaterial::output(std::string_view field, std::span<double> values) const {
  if (field == "cauchy_xx" || field == "cauchy_yy" || field == "cauchy_xy") {
    const int i = field == "cauchy_yy" ? 1 : 0, j = field == "cauchy_xx" ? 0 : 1;
    for (std::size_t q = 0; q < converged_sigma_.size(); ++q) values[q] = converged_sigma_[q](i, j);
    return;
  }
  const std::vector<double>* src = nullptr;
  if (field == "cemented_fraction")
    src = &converged_cemented_;
  else if (field == "coordination")
    src = &converged_z_;
  else if (field == "work_density")
    src = &converged_work_;
  else
    throw fem::Error("RevMaterial: no output field '" + std::string(field) + "'");
  std::copy(src->begin(), src->end(), values.begin());
}

}  // namespace femdem::couple
