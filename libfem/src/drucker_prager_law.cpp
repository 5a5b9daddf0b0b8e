// Drucker-Prager plasticity with linear cohesion softening: return mapping (cone, apex) and
// consistent algorithmic tangent, plane strain (eps33 = 0, sigma33 follows).
#include <cmath>
#include <numbers>

#include "femdem/fem/laws.hpp"

namespace femdem::fem {

namespace {

using Mat3 = Eigen::Matrix3d;
using Mat9 = Eigen::Matrix<double, 9, 9>;

// State layout: plastic strain (11, 22, 33, 12), equivalent plastic strain k.
constexpr std::size_t kStateSize = 5;

Mat3 embed(const Mat2& a) {
  Mat3 b = Mat3::Zero();
  b.topLeftCorner<2, 2>() = a;
  return b;
}

Eigen::Matrix<double, 9, 1> flat(const Mat3& a) {
  Eigen::Matrix<double, 9, 1> v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v(3 * i + j) = a(i, j);
  return v;
}

class DruckerPrager final : public StrainStressLaw {
 public:
  explicit DruckerPrager(const DruckerPragerParameters& p) : p_(p) {
    const double nu = p.poisson;
    G_ = p.young / (2 * (1 + nu));
    K_ = p.young / (3 * (1 - 2 * nu));
    const double tf = std::tan(p.friction_deg * std::numbers::pi / 180);
    const double td = std::tan(p.dilatancy_deg * std::numbers::pi / 180);
    eta_ = 3 * tf / std::sqrt(9 + 12 * tf * tf);
    xi_ = 3 / std::sqrt(9 + 12 * tf * tf);
    eta_bar_ = 3 * td / std::sqrt(9 + 12 * td * td);
  }

  std::string name() const override { return "drucker_prager"; }
  std::size_t state_size() const override { return kStateSize; }

  double cohesion(double k) const {
    const double c = p_.cohesion + p_.softening_modulus * k;
    return p_.softening_modulus < 0 ? std::max(p_.residual_cohesion, c) : c;
  }
  double slope(double k) const {
    if (p_.softening_modulus < 0 && p_.cohesion + p_.softening_modulus * k <= p_.residual_cohesion)
      return 0.0;
    return p_.softening_modulus;
  }

  void evaluate(const Mat2& eps2, std::span<const double> in, Mat2& sigma, double& sigma33, Mat4* D,
                std::span<double> out) const override {
    const Mat3 eps = embed(eps2);
    Mat3 eps_p = Mat3::Zero();
    eps_p(0, 0) = in[0];
    eps_p(1, 1) = in[1];
    eps_p(2, 2) = in[2];
    eps_p(0, 1) = eps_p(1, 0) = in[3];
    const double k_n = in[4];
    const Mat3 I = Mat3::Identity();
    const Mat3 ee = eps - eps_p;
    const double p_tr = K_ * ee.trace();
    const Mat3 s_tr = 2 * G_ * (ee - ee.trace() / 3 * I);
    const double q_tr = std::sqrt(0.5 * (s_tr.array() * s_tr.array()).sum());
    const double scale = std::max(p_.cohesion, 1e-300);
    const double phi_tr = q_tr + eta_ * p_tr - xi_ * cohesion(k_n);

    Mat9 Isym, IxI;
    const auto If = flat(I);
    IxI = If * If.transpose();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k)
          for (int l = 0; l < 3; ++l)
            Isym(3 * i + j, 3 * k + l) = 0.5 * ((i == k) * (j == l) + (i == l) * (j == k));
    const Mat9 Idev = Isym - IxI / 3;

    Mat3 s = s_tr;
    double p = p_tr, k = k_n;
    Mat9 D9;
    if (phi_tr <= 1e-12 * scale) {
      D9 = 2 * G_ * Idev + K_ * IxI;
    } else {
      // Cone return: scalar Newton on the piecewise-linear consistency condition.
      double dg = 0.0;
      for (int it = 0;; ++it) {
        const double r =
            q_tr - G_ * dg + eta_ * (p_tr - K_ * eta_bar_ * dg) - xi_ * cohesion(k_n + xi_ * dg);
        if (std::abs(r) <= 1e-13 * scale) break;
        const double dr = -G_ - K_ * eta_ * eta_bar_ - xi_ * xi_ * slope(k_n + xi_ * dg);
        dg -= r / dr;
        if (it > 50) throw EvaluationFailure("drucker_prager: cone return did not converge");
      }
      if (q_tr - G_ * dg >= 0) {
        const double H = slope(k_n + xi_ * dg);
        const double Ac = 1.0 / (G_ + K_ * eta_ * eta_bar_ + xi_ * xi_ * H);
        const Mat3 n = s_tr / (std::sqrt(2.0) * q_tr);
        const auto nf = flat(n);
        const auto b = (std::sqrt(2.0) * G_ * nf + eta_ * K_ * If).eval();
        D9 = 2 * G_ * (1 - G_ * dg / q_tr) * Idev + 2 * G_ * G_ * dg / q_tr * nf * nf.transpose() -
             std::sqrt(2.0) * G_ * Ac * nf * b.transpose() + K_ * IxI -
             K_ * eta_bar_ * Ac * If * b.transpose();
        s = (1 - G_ * dg / q_tr) * s_tr;
        p = p_tr - K_ * eta_bar_ * dg;
        k = k_n + xi_ * dg;
      } else {
        // Apex return: plastic volumetric strain dv, k grows by alpha dv, p = beta c(k).
        if (!(eta_bar_ > 0) || !(eta_ > 0))
          throw EvaluationFailure(
              "drucker_prager: stress state beyond the cone apex, which needs friction and "
              "dilatancy angles > 0");
        const double alpha = xi_ / eta_bar_, beta = xi_ / eta_;
        double dv = 0.0;
        for (int it = 0;; ++it) {
          const double r = beta * cohesion(k_n + alpha * dv) - p_tr + K_ * dv;
          if (std::abs(r) <= 1e-13 * scale) break;
          dv -= r / (alpha * beta * slope(k_n + alpha * dv) + K_);
          if (it > 50) throw EvaluationFailure("drucker_prager: apex return did not converge");
        }
        const double H = slope(k_n + alpha * dv);
        D9 = K_ * (1 - K_ / (K_ + alpha * beta * H)) * IxI;
        s.setZero();
        p = p_tr - K_ * dv;
        k = k_n + alpha * dv;
      }
    }
    const Mat3 sig = s + p * I;
    sigma = sig.topLeftCorner<2, 2>();
    sigma33 = sig(2, 2);
    if (D) {
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j)
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b) (*D)(2 * i + j, 2 * a + b) = D9(3 * i + j, 3 * a + b);
    }
    // Plastic strain from the elastic compliance of the returned stress (eps33 = 0 total).
    const Mat3 ee_new = s / (2 * G_) + p / (3 * K_) * I;
    const Mat3 ep_new = eps - ee_new;
    out[0] = ep_new(0, 0);
    out[1] = ep_new(1, 1);
    out[2] = ep_new(2, 2);
    out[3] = ep_new(0, 1);
    out[4] = k;
  }

  std::vector<std::string> output_names() const override {
    return {"equivalent_plastic_strain", "cohesion"};
  }
  double output(std::string_view field, std::span<const double> state) const override {
    if (field == "equivalent_plastic_strain") return state[4];
    if (field == "cohesion") return cohesion(state[4]);
    return StrainStressLaw::output(field, state);
  }

 private:
  DruckerPragerParameters p_;
  double G_, K_, eta_, xi_, eta_bar_;
};

}  // namespace

std::shared_ptr<StrainStressLaw> make_drucker_prager(const DruckerPragerParameters& p) {
  if (!(p.young > 0)) throw Error("drucker_prager: young modulus E must be > 0");
  if (!(p.poisson > -1.0 && p.poisson < 0.5))
    throw Error("drucker_prager: poisson ratio must be in (-1, 0.5)");
  if (!(p.cohesion > 0)) throw Error("drucker_prager: cohesion must be > 0");
  if (!(p.friction_deg >= 0 && p.friction_deg < 90))
    throw Error("drucker_prager: friction angle must be in [0, 90) degrees");
  if (!(p.dilatancy_deg >= 0 && p.dilatancy_deg <= p.friction_deg))
    throw Error("drucker_prager: dilatancy angle must be in [0, friction angle]");
  if (!(p.residual_cohesion >= 0 && p.residual_cohesion <= p.cohesion))
    throw Error("drucker_prager: residual cohesion must be in [0, cohesion]");
  auto law = std::make_shared<DruckerPrager>(p);
  // The local return is well posed only while the softening is milder than the elastic
  // stiffness it acts against (G + K eta eta_bar + xi^2 H > 0).
  const double nu = p.poisson, G = p.young / (2 * (1 + nu)), K = p.young / (3 * (1 - 2 * nu));
  const double tf = std::tan(p.friction_deg * std::numbers::pi / 180);
  const double td = std::tan(p.dilatancy_deg * std::numbers::pi / 180);
  const double eta = 3 * tf / std::sqrt(9 + 12 * tf * tf), xi = 3 / std::sqrt(9 + 12 * tf * tf);
  const double eta_bar = 3 * td / std::sqrt(9 + 12 * td * td);
  if (!(G + K * eta * eta_bar + xi * xi * p.softening_modulus > 0))
    throw Error(
        "drucker_prager: softening modulus too negative (need G + K eta eta_bar + xi^2 H > 0)");
  return law;
}

}  // namespace femdem::fem
