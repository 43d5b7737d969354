#pragma once
// The controllers the timing benchmark runs, built the same way on the host (ns per step) and
// on the target images (instruction counts).
//
// When `nanoservo design` has generated the paper design's tables
// (firmware/generated/nanoservo/generated/paper_50hz.hpp) those are used. Until then a
// stand-in with the structure the design produces (tools/design/README.md, "Improper F2" and "Word
// length") is used and reported as such:
//   K          4 sections: 2 biquads + 2 first-order δ sections for the poles at z ≈ 1 - 5e-7
//   internal   1 δ2 section, the 50 Hz internal model on the unit circle
//   θ1         3 biquads (5th-order θ1 (26))
//   θ2         3 biquads (θ2 (37))
//   θ2 W-P     2 biquads (G_m)
// Constant time means the counts depend on these section kinds and counts only, not on the
// coefficient values, so the stand-in gives the step cost of a design of that shape.
#include <array>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/quantize.hpp"

#if __has_include("nanoservo/generated/paper_50hz.hpp")
#include "nanoservo/generated/paper_50hz.hpp"
#define NANOSERVO_BENCH_GENERATED_TABLES 1
#else
#define NANOSERVO_BENCH_GENERATED_TABLES 0
#endif

namespace nanoservo::bench {

inline constexpr const char* kBenchControllerName =
    NANOSERVO_BENCH_GENERATED_TABLES ? "paper_50hz (generated)" : "stand-in (design shape)";

namespace detail {

using numeric::SectionDouble;
constexpr double kOmega0T =
    2.0 * 3.14159265358979323846 * 50.0 / static_cast<double>(kControlRateHz);
// 2 - 2 cos(ω0 T) by its series; libm-free so it is a constant expression.
constexpr double two_minus_two_cos(double x) {
  double term = x * x;  // x^2 / 2! * 2
  double sum = term;
  for (int n = 2; n < 10; ++n) {
    term *= -x * x / static_cast<double>((2 * n - 1) * (2 * n));
    sum += term;
  }
  return sum;
}
constexpr double kResonator = two_minus_two_cos(kOmega0T);

template <std::size_t N>
struct Block {
  std::array<SectionDouble, N> sections;
};

constexpr SectionDouble biquad(double b0, double b1, double b2, double a1, double a2) {
  return {SectionKind::kBiquad, {b0, b1, b2, a1, a2}};
}

template <class Section, std::size_t N>
constexpr CascadeCoefficients<Section> quantized(const std::array<SectionDouble, N>& in) {
  CascadeCoefficients<Section> out{};
  out.section_count = static_cast<std::uint8_t>(N);
  for (std::size_t i = 0; i < N; ++i) static_cast<void>(numeric::quantize(in[i], out.sections[i]));
  return out;
}

template <class Section>
constexpr ControllerCoefficients<Section> stand_in() {
  ControllerCoefficients<Section> c{};
  c.k = quantized<Section>(
      std::array{biquad(5.0, -9.0, 4.1, -1.8, 0.81), biquad(2.0, 0.0, -2.0, -1.6, 0.64),
                 SectionDouble{SectionKind::kDelta1, {1.0, 2.5e-7, 2.5e-7, 0.0, 0.0}},
                 SectionDouble{SectionKind::kDelta1, {1.0, 5.0e-7, 5.0e-7, 0.0, 0.0}}});
  c.internal_model = quantized<Section>(
      std::array{SectionDouble{SectionKind::kDelta2, {1.0, 0.05, 0.01, kResonator, kResonator}}});
  c.theta1 = quantized<Section>(std::array{biquad(0.01, 0.02, 0.01, -1.5, 0.6),
                                           biquad(0.3, 0.0, -0.3, -1.2, 0.4),
                                           biquad(0.1, 0.1, 0.0, -0.5, 0.0)});
  c.theta2 = quantized<Section>(std::array{biquad(0.02, 0.01, 0.0, -1.7, 0.75),
                                           biquad(0.5, -0.4, 0.1, -1.1, 0.3),
                                           biquad(0.2, 0.2, 0.0, -0.3, 0.0)});
  c.theta2_wp = quantized<Section>(
      std::array{biquad(0.02, 0.01, 0.0, -1.7, 0.75), biquad(0.5, -0.4, 0.1, -1.1, 0.3)});
  c.sigma1_v = -1.0F;  // margin below 0 V so small test signals stay unsaturated
  c.sigma2_v = 6.75F;
  c.sample_rate_hz = static_cast<float>(kControlRateHz);
  return c;
}

}  // namespace detail

#if NANOSERVO_BENCH_GENERATED_TABLES
inline constexpr ControllerF32 kBenchControllerF32 = generated::paper_50hz::kControllerF32;
inline constexpr ControllerQ31 kBenchControllerQ31 = generated::paper_50hz::kControllerQ31;
#else
inline constexpr ControllerF32 kBenchControllerF32 = detail::stand_in<SectionF32>();
inline constexpr ControllerQ31 kBenchControllerQ31 = detail::stand_in<SectionQ31>();
#endif

// Sections one robust step executes (K, internal model, θ1, θ2): the size of the equivalent
// plain biquad cascade the step is compared against.
template <class Section>
constexpr unsigned robust_step_sections(const ControllerCoefficients<Section>& c) {
  return unsigned{c.k.section_count} + unsigned{c.internal_model.section_count} +
         unsigned{c.theta1.section_count} + unsigned{c.theta2.section_count};
}

}  // namespace nanoservo::bench
