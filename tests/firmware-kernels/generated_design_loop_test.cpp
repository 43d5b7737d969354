// The checked-in paper designs (firmware/generated) in the Fig. 3 loop against a minimal plant
// stub: the design's own discrete plant model G_m, taken from its W-P block (z·G_m) and run in
// long double. Shows, with the coefficients `nanoservo design` ships:
//  - without saturation, robust, W-P and none give bit-identical DAC commands (ũ = 0 keeps the
//    θ filters at exactly zero);
//  - the loop tracks the paper's reference to the fig12 target (e_m ≤ 5 nm) once the start ramp
//    has died out, in float32 and Q31, because the internal model sits exactly on e^{±jω0T}.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/generated/paper_50hz.hpp"
#include "nanoservo/generated/paper_5hz.hpp"
#include "nanoservo/testing/reference_filters.hpp"

namespace nanoservo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr long double kQ31 = 2147483648.0L;
constexpr double kFs = 20000.0;

// r(t) = 45 sin(2π f t + π/2) + 50 µm, amplitude and offset raised over 0.25 s with a raised
// cosine. The paper's 50 µm amplitude reaches 0 µm, i.e. exactly σ1 = 0 V at every trough, where
// any transient undershoot saturates; 45 µm keeps this test in the linear region it is about.
double reference_um(std::size_t n, double f_hz) {
  const double t = static_cast<double>(n) / kFs;
  const double ramp = t < 0.25 ? 0.5 - 0.5 * std::cos(kPi * t / 0.25) : 1.0;
  return ramp * (50.0 + 45.0 * std::sin(2 * kPi * f_hz * t + kPi / 2));
}

struct LoopRun {
  std::vector<double> dac;  // u_m in volts, every sample
  std::size_t saturated = 0;
  double e_m_nm = 0;  // max |r - y| over the last 0.5 s
};

template <class Format, class Coefficients>
LoopRun run(const Coefficients& coefficients, AntiwindupMode mode, double f_hz, std::size_t steps) {
  constexpr bool kQ = std::same_as<Format, Q31>;
  TrackingController<Format> controller;
  EXPECT_EQ(controller.configure(coefficients), ConfigureStatus::kOk);
  controller.set_mode(mode);
  // z·G_m maps u_m[n] to y[n+1]; in Q31 its input and output are fractions of the full scales.
  testing::ReferenceCascade<long double> plant(coefficients.theta2_wp);
  const long double p_fs = coefficients.scaling.position_full_scale_um;
  const long double v_fs = coefficients.scaling.voltage_full_scale_v;
  long double y = 0;  // plant output in cascade units (µm, or fraction of p_fs)
  LoopRun out;
  for (std::size_t n = 0; n < steps; ++n) {
    const double r = reference_um(n, f_hz);
    typename Format::Sample u_m{};
    if constexpr (kQ) {
      const auto to_q31 = [](long double fraction) {
        return static_cast<std::int32_t>(std::llround(fraction * kQ31));
      };
      u_m = controller.step(to_q31(r / p_fs), to_q31(y));
      out.dac.push_back(static_cast<double>(u_m / kQ31 * v_fs));
      y = plant.step(u_m / kQ31);
    } else {
      u_m = controller.step(static_cast<float>(r), static_cast<float>(y));
      out.dac.push_back(u_m);
      y = plant.step(u_m);
    }
    out.saturated += controller.signals().u_tilde != 0 ? 1U : 0U;
    if (n + 10000 >= steps) {
      const long double y_um = kQ ? y * p_fs : y;
      // y is y[n+1] now; compare with r[n+1].
      out.e_m_nm = std::max(out.e_m_nm,
                            static_cast<double>(std::fabs(reference_um(n + 1, f_hz) - y_um)) * 1e3);
    }
  }
  return out;
}

template <class Format, class Coefficients>
void expect_identical_modes_and_tracking(const Coefficients& coefficients, double f_hz) {
  constexpr std::size_t kSteps = 30000;  // 1.5 s: start ramp 0.25 s, slowest mode ≤ 12.6 ms
  const LoopRun robust = run<Format>(coefficients, AntiwindupMode::kRobust, f_hz, kSteps);
  ASSERT_EQ(robust.saturated, 0U) << "the scenario must stay inside [σ1, σ2]";
  const LoopRun wp = run<Format>(coefficients, AntiwindupMode::kWestonPostlethwaite, f_hz, kSteps);
  const LoopRun none = run<Format>(coefficients, AntiwindupMode::kNone, f_hz, kSteps);
  EXPECT_EQ(robust.dac, wp.dac);
  EXPECT_EQ(robust.dac, none.dac);
  // The command really drives the stroke: the 90 µm swing needs about 6.2 V (14.6 µm/V).
  const auto [lo, hi] = std::minmax_element(robust.dac.end() - 4000, robust.dac.end());
  EXPECT_GT(*hi - *lo, 5.5);
  ::testing::Test::RecordProperty("e_m_nm", std::to_string(robust.e_m_nm));
  std::printf("%s %.0f Hz: e_m over the last 0.5 s %.4f nm\n", Format::kName, f_hz, robust.e_m_nm);
  EXPECT_LE(robust.e_m_nm, 5.0);
}

TEST(GeneratedDesignLoop, Paper50HzF32) {
  expect_identical_modes_and_tracking<F32>(generated::paper_50hz::kControllerF32, 50.0);
}
TEST(GeneratedDesignLoop, Paper50HzQ31) {
  expect_identical_modes_and_tracking<Q31>(generated::paper_50hz::kControllerQ31, 50.0);
}
TEST(GeneratedDesignLoop, Paper5HzF32) {
  expect_identical_modes_and_tracking<F32>(generated::paper_5hz::kControllerF32, 5.0);
}
TEST(GeneratedDesignLoop, Paper5HzQ31) {
  expect_identical_modes_and_tracking<Q31>(generated::paper_5hz::kControllerQ31, 5.0);
}

// Lemma 2 (13) with the shipped tables while the actuator saturates (σ2 = 6.75 V as in
// table2-saturation, the paper's 50 µm amplitude): y_lin must equal G_A,d u_lin, with
// G_A,d = G_m · A_d/Λ_d rebuilt in long double from the same table's W-P block (z·G_m) and
// internal-model block. What remains is rounding plus the mismatch between the separately
// quantized θ1, θ2 and G_m, which the design tool bounds (lemma2.f32/q31_max_rel_residual).
template <class Format, class Coefficients>
double lemma2_residual_nm(const Coefficients& coefficients, std::size_t* saturated) {
  constexpr bool kQ = std::same_as<Format, Q31>;
  Coefficients saturating = coefficients;
  saturating.sigma2_v = 6.75F;
  TrackingController<Format> controller;
  EXPECT_EQ(controller.configure(saturating), ConfigureStatus::kOk);
  controller.set_mode(AntiwindupMode::kRobust);
  testing::ReferenceCascade<long double> plant(coefficients.theta2_wp);
  testing::ReferenceCascade<long double> nominal_im(coefficients.internal_model);
  testing::ReferenceCascade<long double> nominal_gm(coefficients.theta2_wp);
  const long double p_fs = coefficients.scaling.position_full_scale_um;
  const long double v_fs = coefficients.scaling.voltage_full_scale_v;
  const auto value = [](auto sample) -> long double {
    if constexpr (kQ) {
      return sample / kQ31;
    } else {
      return sample;
    }
  };
  long double y = 0, y_lin_nominal = 0, worst = 0;
  *saturated = 0;
  for (std::size_t n = 0; n < 20000; ++n) {
    const double t = static_cast<double>(n) / kFs;
    const double ramp = t < 0.25 ? 0.5 - 0.5 * std::cos(kPi * t / 0.25) : 1.0;
    const double r = ramp * (50.0 + 50.0 * std::sin(2 * kPi * 50.0 * t + kPi / 2));
    typename Format::Sample u_m{};
    if constexpr (kQ) {
      const auto to_q31 = [](long double f) {
        return static_cast<std::int32_t>(std::llround(f * kQ31));
      };
      u_m = controller.step(to_q31(r / p_fs), to_q31(y));
    } else {
      u_m = controller.step(static_cast<float>(r), static_cast<float>(y));
    }
    const auto& s = controller.signals();
    // In Q31 the blocks work on fractions of the full scales: u_lin of v_fs, y_lin of p_fs, and
    // the W-P block maps v_fs fractions to p_fs fractions, so the same cascades apply.
    const long double residual = value(s.y_lin) - y_lin_nominal;
    worst = std::max(worst, std::fabs(residual) * (kQ ? p_fs : 1.0L));
    y_lin_nominal = nominal_gm.step(nominal_im.step(value(s.u_lin)));
    y = plant.step(value(u_m));
    *saturated += s.u_tilde != 0 ? 1U : 0U;
  }
  (void)v_fs;
  return static_cast<double>(worst) * 1e3;
}

TEST(GeneratedDesignLoop, Paper50HzLemma2WhileSaturated) {
  std::size_t saturated_f32 = 0, saturated_q31 = 0;
  const double f32_nm =
      lemma2_residual_nm<F32>(generated::paper_50hz::kControllerF32, &saturated_f32);
  const double q31_nm =
      lemma2_residual_nm<Q31>(generated::paper_50hz::kControllerQ31, &saturated_q31);
  std::printf(
      "Lemma 2 residual with paper_50hz, sigma2 6.75 V: f32 %.4f nm (%zu saturated), "
      "q31 %.4f nm (%zu saturated)\n",
      f32_nm, saturated_f32, q31_nm, saturated_q31);
  EXPECT_GT(saturated_f32, 100U);  // saturation really is active
  EXPECT_GT(saturated_q31, 100U);
  // The 1.2 nm encoder step is what the loop can resolve at all (tools/design/README.md,
  // "Encoder").
  EXPECT_LE(q31_nm, 1.2);
  EXPECT_LE(f32_nm, 1.2);
}

}  // namespace
}  // namespace nanoservo
