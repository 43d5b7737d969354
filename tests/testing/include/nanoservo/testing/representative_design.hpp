#pragma once
// A controller with realistic section counts for cost measurements (benchmarks, callgrind):
// K 4 sections, internal model 2, θ1 3, θ2 3, θ2_wp 2, i.e. a 12-section robust-AW step, with
// both δ and biquad kernels. It is the dyadic loop of test_loop.hpp with extra sections that
// leave the loop's behaviour near 50 Hz intact: a δ1 lag-lead (δ + 1e-6)/(δ + 5e-7) in K (a
// pole at z = 1 - 5e-7, gain 2 below 0.003 Hz) and unity-gain 5 kHz / 8 kHz low-passes.
// Kernel cost depends on the section kind only, never on the coefficient values.
#include <algorithm>
#include <cmath>

#include "nanoservo/testing/reference_filters.hpp"
#include "nanoservo/testing/test_loop.hpp"

namespace nanoservo::testing {

inline numeric::SectionDouble unity_lowpass(double hz) {
  const double w = std::tan(3.14159265358979323846 * hz / kLoopFs), q = 0.7071;
  const double n = 1.0 + w / q + w * w;
  return {SectionKind::kBiquad,
          {w * w / n, 2 * w * w / n, w * w / n, 2 * (w * w - 1) / n, (1 - w / q + w * w) / n}};
}

inline LoopDesign representative_design(double gain_k = 1.0, double gain_theta2 = 1.0) {
  LoopDesign d = loop_design(gain_k, gain_theta2);
  d.k.push_back({SectionKind::kDelta1, {1.0, 1e-6, 5e-7, 0.0, 0.0}});
  d.k.push_back(unity_lowpass(5000.0));
  d.k.push_back(unity_lowpass(5000.0));
  d.internal_model.push_back(unity_lowpass(8000.0));
  d.theta1.push_back(unity_lowpass(8000.0));
  d.theta2.push_back(unity_lowpass(8000.0));
  d.theta2_wp.push_back(unity_lowpass(8000.0));
  return d;
}

template <class Section>
ControllerCoefficients<Section> build_controller(const LoopDesign& d, float sigma1_v,
                                                 float sigma2_v) {
  ControllerCoefficients<Section> c;
  c.k = to_cascade<Section>(d.k);
  c.internal_model = to_cascade<Section>(d.internal_model);
  c.theta1 = to_cascade<Section>(d.theta1);
  c.theta2 = to_cascade<Section>(d.theta2);
  c.theta2_wp = to_cascade<Section>(d.theta2_wp);
  c.sigma1_v = sigma1_v;
  c.sigma2_v = sigma2_v;
  return c;
}

inline ControllerF32 representative_f32(float sigma1_v, float sigma2_v) {
  return build_controller<SectionF32>(representative_design(), sigma1_v, sigma2_v);
}
inline ControllerQ31 representative_q31(float sigma1_v, float sigma2_v) {
  return build_controller<SectionQ31>(
      representative_design(kErrorFs / kVoltageFs, kVoltageFs / kPositionFs), sigma1_v, sigma2_v);
}

// A straightforward double-precision implementation of the same Fig. 3 step, for comparison
// (std::vector cascades, no format policy, no saturation counting).
class DoubleReferenceController {
 public:
  DoubleReferenceController(const LoopDesign& d, double sigma1, double sigma2)
      : k_(d.k),
        im_(d.internal_model),
        theta1_(d.theta1),
        theta2_(d.theta2),
        sigma1_(sigma1),
        sigma2_(sigma2) {}

  double step(double r, double y) {
    const double y_lin = y + y_d_;
    const double u_lin = k_.step(r - y_lin);
    const double u = im_.step(u_lin - u_d_);
    const double u_m = std::min(std::max(u, sigma1_), sigma2_);
    const double u_tilde = u - u_m;
    u_d_ = theta1_.step(u_tilde);
    y_d_ = theta2_.step(u_tilde);
    return u_m;
  }

 private:
  ReferenceCascade<double> k_, im_, theta1_, theta2_;
  double sigma1_, sigma2_;
  double u_d_ = 0, y_d_ = 0;
};

}  // namespace nanoservo::testing
