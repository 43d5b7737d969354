#pragma once
// The coefficient tables that `nanoservo design` generates and the firmware executes.
// This header is the contract between the design tool (tools/design), the code generator, the
// coefficient blob and the kernels. Change it only together with all of them and bump
// kCoefficientLayoutVersion.
//
// Every block of Fig. 3 is a cascade of at most kMaxSections sections. Each section has one of
// three structures, chosen by the design tool per section
// (tools/design/README.md, "Word length"):
//
//   kBiquad  H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)
//            c = {b0, b1, b2, a1, a2}. float32: transposed direct form II.
//            Q31: direct form I, 64-bit accumulator, 64-bit feedback state
//            (arm_biquad_cas_df1_32x64_q31 style).
//   kDelta1  H(z) = (d1 (z-1) + d0) / ((z-1) + c0)             c = {d1, d0, c0, 0, 0}
//   kDelta2  H(z) = (d2 (z-1)^2 + d1 (z-1) + d0)
//                   / ((z-1)^2 + c1 (z-1) + c0)                 c = {d2, d1, d0, c1, c0}
//            The δ-operator forms store 1 - p (and its second-order analogue) directly, so a
//            pole at z = 1 - 2.5e-7 or on the unit circle at e^{±jω0T} keeps its full relative
//            precision. The 50 Hz internal model is a kDelta2 section with c1 = c0 = 2 - 2cos ω0T,
//            which puts its poles exactly on the unit circle whatever the rounding of c0.
//
// Q31 coefficients are stored as mantissa and exponent: value = mantissa * 2^(exponent - 31),
// mantissa in [-2^31, 2^31). For kBiquad all five exponents are equal (CMSIS postShift).
#include <array>
#include <cstdint>

namespace nanoservo {

inline constexpr std::uint32_t kCoefficientLayoutVersion = 1;
inline constexpr std::size_t kMaxSections = 8;
inline constexpr std::size_t kSectionCoefficients = 5;

enum class SectionKind : std::uint8_t { kBiquad = 0, kDelta1 = 1, kDelta2 = 2 };

struct SectionF32 {
  SectionKind kind = SectionKind::kBiquad;
  std::array<float, kSectionCoefficients> c{};
};

struct SectionQ31 {
  SectionKind kind = SectionKind::kBiquad;
  std::array<std::int32_t, kSectionCoefficients> mantissa{};
  std::array<std::int8_t, kSectionCoefficients> exponent{};
};

template <class Section>
struct CascadeCoefficients {
  std::uint8_t section_count = 0;
  std::array<Section, kMaxSections> sections{};
};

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
  float sample_rate_hz = 20000.0F;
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
