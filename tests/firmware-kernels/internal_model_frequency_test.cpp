// The 50 Hz internal model as a kDelta2 section keeps its frequency (tools/design/README.md, "Word
// length"): measured from the free recursion of the kernels over 10^6 samples (2500 periods),
// against the frequency its quantized coefficients realize and the quantization bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/numeric/section_q31.hpp"

namespace nanoservo::numeric {
namespace {

constexpr double kFs = 20000.0;
constexpr double kF0 = 50.0;
constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kSamples = 1000000;

// Frequency from linearly interpolated zero crossings of the free response, skipping the
// impulse sample itself (the feedthrough d2 x is not part of the oscillation).
double measured_frequency(const std::vector<double>& y) {
  double first = -1, last = -1;
  std::size_t crossings = 0;
  for (std::size_t n = 2; n < y.size(); ++n) {
    if ((y[n - 1] < 0) != (y[n] < 0) && y[n] != y[n - 1]) {
      const double t = static_cast<double>(n - 1) + y[n - 1] / (y[n - 1] - y[n]);
      if (first < 0) first = t;
      last = t;
      ++crossings;
    }
  }
  return 0.5 * static_cast<double>(crossings - 1) / (last - first) * kFs;
}

// Poles of δ² + c1 δ + c0 with c1 = c0 = κ: z² - (2 - κ) z + 1, cos θ = 1 - κ/2.
double realized_frequency(double kappa) {
  return std::acos(1 - kappa / 2) * kFs / (2 * kPi);
}

const double kKappa = 2 - 2 * std::cos(2 * kPi * kF0 / kFs);
const SectionDouble kResonator{SectionKind::kDelta2, {1.0, 0.0, 0.0, kKappa, kKappa}};
// df/dκ = fs / (2π) / (2 sin θ0)
const double kFrequencyPerKappa = kFs / (2 * kPi) / (2 * std::sin(2 * kPi * kF0 / kFs));
const double kTheta0 = 2 * kPi * kF0 / kFs;
// Zero crossings: a sine is linear at its zeros, so interpolation error is dominated by the
// output resolution over the slope, here below 4e-6 samples per crossing (Q31 LSB over a slope
// of 1.2e-4 per sample), i.e. ~2e-10 Hz over the 50 s span; 1e-9 Hz leaves margin.
constexpr double kMeasurementResolutionHz = 1e-9;
// The recursion's own rounding acts like a perturbation of κ: the additions into s1, s2 (of
// size ~θ0 |y|) carry up to 2 rounding units against the κ |y| = θ0² |y| term, a relative κ
// perturbation of at most 2 unit / θ0 (unit = u = 2^-24 for float32, 2^-58 / amplitude for Q31).
double recursion_bound(double relative_unit) {
  return kFrequencyPerKappa * kKappa * 2 * relative_unit / kTheta0;
}

TEST(InternalModel, Float32DeltaKeepsFiftyHertz) {
  SectionF32 q;
  ASSERT_EQ(quantize(kResonator, q), QuantizeStatus::kOk);
  PreparedSectionF32 k = prepare(q);
  std::vector<double> y(kSamples);
  for (std::size_t n = 0; n < kSamples; ++n) y[n] = step_section(k, n == 0 ? 0.5F : 0.0F);
  const double f_q = realized_frequency(static_cast<double>(q.c[4]));
  const double bound = kFrequencyPerKappa * kKappa * std::ldexp(1.0, -24);
  const double f = measured_frequency(y);
  std::printf("float32 δ2: measured %.9f Hz, coefficients %.9f Hz, bound ±%.2e Hz\n", f, f_q,
              bound);
  EXPECT_LE(std::abs(f_q - kF0), bound);
  EXPECT_NEAR(f, f_q, recursion_bound(std::ldexp(1.0, -24)) + kMeasurementResolutionHz);
  // The oscillation neither dies nor grows: amplitude over the last period within 0.1%.
  double peak_first = 0, peak_last = 0;
  for (std::size_t n = 0; n < 400; ++n) peak_first = std::max(peak_first, std::abs(y[n + 400]));
  for (std::size_t n = kSamples - 400; n < kSamples; ++n) {
    peak_last = std::max(peak_last, std::abs(y[n]));
  }
  EXPECT_NEAR(peak_last / peak_first, 1.0, 1e-3);
}

TEST(InternalModel, Q31DeltaKeepsFiftyHertz) {
  SectionQ31 q;
  ASSERT_EQ(quantize(kResonator, q), QuantizeStatus::kOk);
  PreparedSectionQ31 k = prepare(q);
  std::vector<double> y(kSamples);
  std::uint32_t saturations = 0;
  for (std::size_t n = 0; n < kSamples; ++n) {
    y[n] = step_section(k, n == 0 ? (1 << 30) : 0, saturations);
  }
  EXPECT_EQ(saturations, 0U);
  const double f_q = realized_frequency(q31_coefficient_value(q.mantissa[4], q.exponent[4]));
  const double bound = kFrequencyPerKappa * std::ldexp(1.0, q.exponent[4] - 32);
  const double f = measured_frequency(y);
  std::printf("Q31 δ2: measured %.9f Hz, coefficients %.9f Hz, bound ±%.2e Hz\n", f, f_q, bound);
  EXPECT_LE(std::abs(f_q - kF0), bound);
  const double amplitude = 0.5 * kTheta0;  // residue of (z-1)²/Λ at its poles, for x = 0.5
  EXPECT_NEAR(f, f_q, recursion_bound(std::ldexp(1.0, -58) / amplitude) + kMeasurementResolutionHz);
}

// The same resonator as a float32 direct-form biquad (a1 = -2cos ω0T rounded, a2 = 1) is off
// by ~3 mHz: the error the δ form removes.
TEST(InternalModel, Float32BiquadMissesFiftyHertz) {
  const double a1 = -2 * std::cos(2 * kPi * kF0 / kFs);
  SectionF32 q;
  ASSERT_EQ(quantize(SectionDouble{SectionKind::kBiquad, {1.0, 0.0, 0.0, a1, 1.0}}, q),
            QuantizeStatus::kOk);
  PreparedSectionF32 k = prepare(q);
  std::vector<double> y(kSamples);
  for (std::size_t n = 0; n < kSamples; ++n) y[n] = step_section(k, n == 0 ? 0.5F : 0.0F);
  const double f = measured_frequency(y);
  const double f_q = std::acos(-static_cast<double>(q.c[3]) / 2) * kFs / (2 * kPi);
  std::printf("float32 biquad: measured %.6f Hz, coefficients %.6f Hz\n", f, f_q);
  EXPECT_NEAR(f, f_q, 1e-4);
  EXPECT_GT(std::abs(f - kF0), 1e-3);
}

}  // namespace
}  // namespace nanoservo::numeric
