#include "femdem/dem/load_path.hpp"

#include <algorithm>
#include <cmath>

#include "femdem/dem/error.hpp"

namespace femdem::dem {

PathKind path_kind(const std::string& name) {
  if (name == "biaxial") return PathKind::kBiaxial;
  if (name == "isotropic") return PathKind::kIsotropic;
  if (name == "shear") return PathKind::kShear;
  throw DemError("unknown path '" + name + "' (expected biaxial, isotropic, shear or a YAML file)");
}

double path_strain(const Rev& rev, PathKind kind) {
  const Eigen::Matrix2d f = deformation_gradient(rev.state());
  return kind == PathKind::kShear ? f(1, 0) : 1.0 - f(0, 0);
}

PathReport run_path(Rev& rev, PathKind kind, const PathOptions& options,
                    const std::function<void(const Rev&)>& observe) {
  if (!(options.rate > 0.0)) throw DemError("loading path: the rate must be positive");
  CellControl control = kind == PathKind::kBiaxial ? CellControl::biaxial(options.rate, 1.0)
                        : kind == PathKind::kIsotropic
                            ? CellControl::isotropic_strain(options.rate)
                            : CellControl::simple_shear(options.rate, 1.0);
  control.servo_periods = options.servo_periods;
  const double step_strain = options.rate * rev.state().time_step;
  const std::uint64_t correct_every = 50;
  if (observe) observe(rev);
  double next_output = path_strain(rev, kind) + options.output_every;
  PathReport report;
  double deviation_sum = 0.0;
  std::uint64_t samples = 0;
  while (path_strain(rev, kind) < options.final_strain - 0.5 * step_strain) {
    const Eigen::Matrix2d f = deformation_gradient(rev.state());
    // d(1 - F11)/dt = -L11 F11 = rate  =>  L11 = -rate / F11.
    if (kind != PathKind::kShear) control.strain_rate[0] = -options.rate / f(0, 0);
    if (kind == PathKind::kIsotropic) control.strain_rate[1] = -options.rate / f(1, 1);
    const double left = (options.final_strain - path_strain(rev, kind)) / step_strain;
    const auto steps =
        std::clamp<std::uint64_t>(static_cast<std::uint64_t>(std::llround(left)), 1, correct_every);
    rev.advance(control, steps);
    const Eigen::Matrix2d& sigma = rev.contact_stress();
    const double measured[3] = {sigma(0, 0), sigma(1, 1), 0.5 * (sigma(0, 1) + sigma(1, 0))};
    double deviation = 0.0;
    for (int c = 0; c < 3; ++c)
      if (control.mode[c] == ControlMode::kStress)
        deviation = std::max(deviation, std::abs(measured[c] - control.target_stress[c]));
    deviation_sum += deviation;
    ++samples;
    report.max_stress_deviation = std::max(report.max_stress_deviation, deviation);
    if (path_strain(rev, kind) >= next_output - 0.5 * step_strain) {
      if (observe) observe(rev);
      next_output += options.output_every;
    }
  }
  if (samples > 0) report.stress_control_error = deviation_sum / static_cast<double>(samples);
  return report;
}

void run_deformation_path(Rev& rev, const std::vector<Eigen::Matrix2d>& points, double rate,
                          double output_every, const std::function<void(const Rev&)>& observe) {
  if (!(rate > 0.0) || !(output_every > 0.0))
    throw DemError("deformation path: rate and output interval must be positive");
  if (observe) observe(rev);
  for (const Eigen::Matrix2d& target : points) {
    const Eigen::Matrix2d from = deformation_gradient(rev.state());
    const double span = (target - from).cwiseAbs().maxCoeff();
    const int pieces = std::max(1, static_cast<int>(std::ceil(span / output_every - 1e-9)));
    for (int p = 1; p <= pieces; ++p) {
      const Eigen::Matrix2d goal = from + (target - from) * (static_cast<double>(p) / pieces);
      rev.deform_to(goal, span / pieces / rate);
      if (observe) observe(rev);
    }
  }
}

}  // namespace femdem::dem
