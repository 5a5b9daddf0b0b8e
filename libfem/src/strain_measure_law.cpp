// Lifting strain/stress laws to the deformation gradient.
#include <vector>

#include "femdem/fem/laws.hpp"

namespace femdem::fem {

double StrainStressLaw::output(std::string_view field, std::span<const double> state) const {
  throw Error("law '" + name() + "' has no output field '" + std::string(field) + "'");
}

namespace {

class StrainMeasureLaw final : public PointwiseLaw {
 public:
  StrainMeasureLaw(std::shared_ptr<const StrainStressLaw> law, StrainMeasure measure)
      : law_(std::move(law)), measure_(measure) {}

  std::string name() const override { return law_->name(); }
  std::size_t state_size() const override { return law_->state_size() + 1; }
  void initial_state(std::span<double> state) const override {
    law_->initial_state(state.first(law_->state_size()));
    state.back() = 0.0;
  }

  void evaluate(const Mat2& F, std::span<const double> in, Mat2& P, Mat4* A,
                std::span<double> out) const override {
    const std::size_t m = law_->state_size();
    Mat2 eps;
    if (measure_ == StrainMeasure::linear) {
      const Mat2 H = F - Mat2::Identity();
      eps = 0.5 * (H + H.transpose());
    } else {
      eps = 0.5 * (F.transpose() * F - Mat2::Identity());
    }
    Mat2 sigma;
    Mat4 D;
    law_->evaluate(eps, in.first(m), sigma, out[m], A ? &D : nullptr, out.first(m));
    if (measure_ == StrainMeasure::linear) {
      P = sigma;
      if (A) {
        // d eps / dF = sym: average D over its last index pair.
        for (int i = 0; i < 2; ++i)
          for (int j = 0; j < 2; ++j)
            for (int k = 0; k < 2; ++k)
              for (int l = 0; l < 2; ++l)
                (*A)(2 * i + j, 2 * k + l) =
                    0.5 * (D(2 * i + j, 2 * k + l) + D(2 * i + j, 2 * l + k));
      }
    } else {
      P = F * sigma;
      if (A) {
        // A_iJkL = delta_ik S_LJ + F_iI D_IJML F_kM (dE_ML/dF_kL symmetrized through D).
        for (int i = 0; i < 2; ++i)
          for (int J = 0; J < 2; ++J)
            for (int k = 0; k < 2; ++k)
              for (int L = 0; L < 2; ++L) {
                double a = (i == k) ? sigma(L, J) : 0.0;
                for (int I = 0; I < 2; ++I)
                  for (int M = 0; M < 2; ++M)
                    a += F(i, I) * 0.5 * (D(2 * I + J, 2 * M + L) + D(2 * I + J, 2 * L + M)) *
                         F(k, M);
                (*A)(2 * i + J, 2 * k + L) = a;
              }
      }
    }
  }

  std::vector<std::string> output_names() const override {
    auto names = law_->output_names();
    names.push_back(measure_ == StrainMeasure::linear ? "stress_33" : "pk2_stress_33");
    return names;
  }
  double output(std::string_view field, std::span<const double> state) const override {
    if (field == "stress_33" || field == "pk2_stress_33") return state.back();
    return law_->output(field, state.first(law_->state_size()));
  }

 private:
  std::shared_ptr<const StrainStressLaw> law_;
  StrainMeasure measure_;
};

}  // namespace

std::shared_ptr<PointwiseLaw> with_strain_measure(std::shared_ptr<const StrainStressLaw> law,
                                                  StrainMeasure measure) {
  if (!law) throw Error("with_strain_measure: null law");
  return std::make_shared<StrainMeasureLaw>(std::move(law), measure);
}

}  // namespace femdem::fem
