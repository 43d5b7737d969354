#pragma once
// A small, fully consistent Fig. 3 design for closed-loop tests and benchmarks (host only).
// Every coefficient is a short dyadic fraction, so float32 and Q31 hold all of them exactly and
// the blocks are consistent to the last bit: θ2 = G_m (1 + θ̃1), θ1 = θ̃1 Λ/A, IM = A/Λ, by
// polynomial multiplication of the factors below. Differences between the identities of the
// paper and the firmware's results are then pure arithmetic rounding.
//
//   plant     G_m = b z^-1 / A,  A = (1 - 7/8 z^-1)(1 - 1/2 z^-1),  b = 1 µm/V (DC gain 16)
//   model     Λ = 1 - (2 - κ) z^-1 + z^-2, κ = 2^-12 (internal model at 49.74 Hz, exact)
//   θ̃1        = (1/4) z^-1 / (1 - 3/4 z^-1)
//   K         = k (1 - c z^-1) / (1 - d z^-1), k = 236/1024, c = 57/64, d = 23/64; it
//             stabilizes G_A = b z^-1/Λ with closed-loop poles of radius 0.713.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::testing {

inline constexpr double kLoopFs = static_cast<double>(kControlRateHz);
inline constexpr double kKappa = 1.0 / 4096.0;
inline constexpr double kPlantB = 1.0;
inline constexpr double kA1 = -1.375, kA2 = 0.4375;
inline constexpr double kK = 236.0 / 1024.0, kKc = 57.0 / 64.0, kKd = 23.0 / 64.0;
inline const double kInternalModelHz =
    std::acos(1 - kKappa / 2) * kLoopFs / (2 * 3.14159265358979323846);

// Signal full scales of the Q31 build (ControllerScaling defaults).
inline constexpr double kPositionFs = 128.0, kErrorFs = 8.0, kVoltageFs = 32.0;

struct LoopDesign {
  // Cascades in physical units (F32): K µm->V, IM V->V, θ1 V->V, θ2 V->µm.
  std::vector<numeric::SectionDouble> k, internal_model, theta1, theta2, theta2_wp;
};

// gain_k and gain_theta2 rescale the first section of K and θ2 (1 for physical units, the full
// scale ratios for Q31).
inline LoopDesign loop_design(double gain_k = 1.0, double gain_theta2 = 1.0) {
  using numeric::SectionDouble;
  constexpr SectionKind B = SectionKind::kBiquad;
  LoopDesign d;
  d.k = {SectionDouble{B, {gain_k * kK, -gain_k * kK * kKc, 0.0, -kKd, 0.0}}};
  // A/Λ in δ form: A = δ² + 0.625 δ + 0.0625, Λ = δ² + κ δ + κ.
  d.internal_model = {SectionDouble{SectionKind::kDelta2, {1.0, 0.625, 0.0625, kKappa, kKappa}}};
  d.theta1 = {SectionDouble{B, {1.0, -(2 - kKappa), 1.0, kA1, kA2}},
              SectionDouble{B, {0.25, 0.0, 0.0, -0.75, 0.0}}};
  d.theta2 = {SectionDouble{B, {gain_theta2 * kPlantB, 0.0, 0.0, kA1, kA2}},
              SectionDouble{B, {1.0, -0.5, 0.0, -0.75, 0.0}}};
  d.theta2_wp = {SectionDouble{B, {gain_theta2 * kPlantB, 0.0, 0.0, kA1, kA2}}};
  return d;
}

template <class Section>
CascadeCoefficients<Section> to_cascade(const std::vector<numeric::SectionDouble>& sections) {
  CascadeCoefficients<Section> c;
  c.section_count = static_cast<std::uint8_t>(sections.size());
  for (std::size_t i = 0; i < sections.size(); ++i) {
    if (numeric::quantize(sections[i], c.sections[i]) != numeric::QuantizeStatus::kOk) {
      std::abort();
    }
  }
  return c;
}

inline ControllerF32 controller_f32(float sigma2_v) {
  const LoopDesign d = loop_design();
  ControllerF32 c;
  c.k = to_cascade<SectionF32>(d.k);
  c.internal_model = to_cascade<SectionF32>(d.internal_model);
  c.theta1 = to_cascade<SectionF32>(d.theta1);
  c.theta2 = to_cascade<SectionF32>(d.theta2);
  c.theta2_wp = to_cascade<SectionF32>(d.theta2_wp);
  c.sigma1_v = 0.0F;
  c.sigma2_v = sigma2_v;
  return c;
}

// Q31 cascades act on normalized signals: K scaled by e_fs / v_fs, θ2 by v_fs / p_fs.
inline ControllerQ31 controller_q31(float sigma2_v) {
  const LoopDesign d = loop_design(kErrorFs / kVoltageFs, kVoltageFs / kPositionFs);
  ControllerQ31 c;
  c.k = to_cascade<SectionQ31>(d.k);
  c.internal_model = to_cascade<SectionQ31>(d.internal_model);
  c.theta1 = to_cascade<SectionQ31>(d.theta1);
  c.theta2 = to_cascade<SectionQ31>(d.theta2);
  c.theta2_wp = to_cascade<SectionQ31>(d.theta2_wp);
  c.sigma1_v = 0.0F;
  c.sigma2_v = sigma2_v;
  return c;
}

// The plant G_m in long double: y[n] = -a1 y[n-1] - a2 y[n-2] + b u[n-1].
struct PlantStub {
  long double y1 = 0, y2 = 0, u1 = 0;
  long double output() const { return -kA1 * y1 - kA2 * y2 + kPlantB * u1; }
  void commit(long double y, long double u) {
    y2 = y1;
    y1 = y;
    u1 = u;
  }
};

// G_A = b z^-1 / Λ in long double, the nominal linear map u_lin -> y_lin (Lemma 2).
struct NominalLinearResponse {
  long double y1 = 0, y2 = 0, u1 = 0;
  long double gain = kPlantB;
  long double step(long double u) {
    const long double y = (2 - kKappa) * y1 - y2 + gain * u1;
    y2 = y1;
    y1 = y;
    u1 = u;
    return y;
  }
};

// G_m as a filter (for propagating errors), output at n from inputs up to n - 1.
struct PlantFilter {
  PlantStub p;
  long double gain = 1;
  long double step(long double u) {
    const long double y = p.output();
    p.commit(y, gain * u);
    return y;
  }
};

// Reference r(n) = ramp(n) (50 + 45 sin(2π f_IM n / fs)) µm, ramp over 1000 samples.
inline double reference_um(std::size_t n) {
  const double ramp = n < 1000 ? static_cast<double>(n) / 1000.0 : 1.0;
  const double phase =
      2 * 3.14159265358979323846 * kInternalModelHz * static_cast<double>(n) / kLoopFs;
  return ramp * (50.0 + 45.0 * std::sin(phase));
}

}  // namespace nanoservo::testing
