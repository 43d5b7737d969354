#pragma once
// The coefficient tables that `nanoservo design` generates and the firmware executes.
// This header is the contract between the design tool (tools/design), the code generator, the
// coefficient blob and the kernels. Change it only together with all of them and bump
// kCoefficientLayoutVersion.
//
// Every block of Fig. 3 is a cascade of at most kMaxSections sections of the kinds that
// numeric/section_coefficients.hpp defines.
#include <array>
#include <cstdint>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo {

inline constexpr std::uint32_t kCoefficientLayoutVersion = 2;
// Q31 signal scaling: a Q31 value x represents x * 2^-31 * full_scale. All full scales are
// powers of two so that conversions between signals are shifts.
struct ControllerScaling {
  float position_full_scale_um = 128.0F;  // r, y, y_d, y_lin
  float error_full_scale_um = 8.0F;       // e (input of K)
  float voltage_full_scale_v = 32.0F;     // u_lin, u, u_m, ũ, u_d
};

// The adaptive model of the `adaptive` antiwindup mode (tools/design/README.md, "Adaptive
// internal-model control"): the gain ĝ of G̃ = ĝ·G_m is estimated from u_m and y by a normalized
// gradient law with forgetting factor λ = 1 - forgetting_rate. The same values serve both
// formats (the Q31 build converts them in configure()); the two rates are powers of two so that
// the Q31 law uses shifts.
struct AdaptiveModelParameters {
  float gain_initial = 1.0F;  // ĝ at configure(), set_mode() and reset()
  float gain_min = 0.5F;      // ĝ is clamped to [gain_min, gain_max]
  float gain_max = 1.5F;
  float max_gain_step = 0x1p-12F;    // |ĝ[n+1] - ĝ[n]| bound per sample
  float forgetting_rate = 0x1p-10F;  // 1 - λ: high-pass of u_m and y and the power average
  float step_size = 0.5F;            // μ of the normalized gradient step
  float power_floor_um2 = 2.0F;      // R_min added to the power estimate, µm²
  // The input bound theta2_wp's Q31 node scaling holds (tools/design/realize/README.md, rule 4a,
  // saturation_excess_bound_v). The Q31 model m = G_m u_m runs on u_m / 2^s with 2^s the
  // smallest power of two that brings max(|σ1|, |σ2|) within it, and shifts its output back.
  float model_input_bound_v = 1.0F;
};

// One complete controller for one numeric format. Blocks as in Fig. 3, realized as
// tools/design/README.md, "Improper F2" describes:
//   k            u_lin = K(e)
//   internal_model   u = A_d/Λ_d (u_lin - u_d)      = (1 - F)^-1 (u_lin - u_d), F = F1·F2
//   theta1       u_d[n+1] = z·θ1(ũ)[n]               robust mode
//   theta2       y_d[n+1] = z·θ2(ũ)[n]               robust mode, θ2 = G_m (1 + θ̃1) in z
//   theta2_wp    y_d[n+1] = z·G_m(ũ)[n]              W-P mode with M = I
//                y_d[n+1] = ĝ·z·G_m(ũ)[n]; m[n+1] = z·G_m(u_m)[n]   adaptive mode
// θ1 and θ2 are strictly proper in discrete time, so storing z·θ as a proper cascade evaluated
// at the end of a step gives next sample's u_d and y_d without an algebraic loop.
template <class Section>
struct ControllerCoefficients {
  CascadeCoefficients<Section> k;
  CascadeCoefficients<Section> internal_model;
  CascadeCoefficients<Section> theta1;
  CascadeCoefficients<Section> theta2;
  CascadeCoefficients<Section> theta2_wp;
  float sigma1_v = 0.0F;   // lower actuator bound, DAC volts
  float sigma2_v = 10.0F;  // upper actuator bound, DAC volts
  float sample_rate_hz = static_cast<float>(kControlRateHz);
  ControllerScaling scaling{};  // used by the Q31 build only
  AdaptiveModelParameters adaptive{};
};

// Whether a loop running at running_hz may use coefficients discretized at designed_hz (the
// blob's sample_rate_hz): within 1 ppm, since the design tool writes the rate it discretized at,
// a configuration states the rate the timer runs at, and both pass through float32. ServoApp
// refuses a mismatch; the sim runner checks a scenario with the same rule before it runs.
constexpr bool same_sample_rate(float running_hz, float designed_hz) {
  const float difference = running_hz - designed_hz;
  return (difference < 0.0F ? -difference : difference) <= 1e-6F * designed_hz;
}

using ControllerF32 = ControllerCoefficients<SectionF32>;
using ControllerQ31 = ControllerCoefficients<SectionQ31>;

}  // namespace nanoservo
