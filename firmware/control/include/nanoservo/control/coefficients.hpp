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

inline constexpr std::uint32_t kCoefficientLayoutVersion = 1;
// Q31 signal scaling: a Q31 value x represents x * 2^-31 * full_scale. All full scales are
// powers of two so that conversions between signals are shifts.
struct ControllerScaling {
  float position_full_scale_um = 128.0F;  // r, y, y_d, y_lin
  float error_full_scale_um = 8.0F;       // e (input of K)
  float voltage_full_scale_v = 32.0F;     // u_lin, u, u_m, ũ, u_d
};

// One complete controller for one numeric format. Blocks as in Fig. 3, realized as
// tools/design/README.md, "Improper F2" describes:
//   k            u_lin = K(e)
//   internal_model   u = A_d/Λ_d (u_lin - u_d)      = (1 - F)^-1 (u_lin - u_d), F = F1·F2
//   theta1       u_d[n+1] = z·θ1(ũ)[n]               robust mode
//   theta2       y_d[n+1] = z·θ2(ũ)[n]               robust mode, θ2 = G_m (1 + θ̃1) in z
//   theta2_wp    y_d[n+1] = z·G_m(ũ)[n]              W-P mode with M = I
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
