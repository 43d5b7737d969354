// The triangle with rounded turn-arounds (unit_waveforms.hpp, unit_rounded_triangle_q31): its
// formula, exact values at known phases, the peak-to-peak range the generator keeps, the line
// velocity and turn-around acceleration the rounding bounds, and Q31 against float32.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "nanoservo/reference/reference_generator.hpp"

namespace {

using namespace nanoservo;
using namespace nanoservo::reference;

constexpr double kPi = 3.14159265358979323846;
constexpr double kQ31 = 2147483648.0;

// g of unit_waveforms.hpp in double, x the phase in periods.
double rounded_triangle(double x, double rho) {
  const double delta = rho / 4.0;
  const double slope = 1.0 / (0.25 - delta * (1.0 - 2.0 / kPi));
  const double half = x < 0.5 ? x : x - 0.5;
  const double q = std::abs(half - 0.25);
  const double g =
      q >= delta ? slope * (0.25 - q)
                 : 1.0 - 2.0 * slope * delta / kPi * (1.0 - std::cos(kPi * q / (2.0 * delta)));
  return x < 0.5 ? g : -g;
}

// The unit sine's error (2.95e-7, unit_waveforms.hpp) scaled by A_b ≤ 1, the line's rounding
// (K to 2^-30 over at most 2^30 phase units, and the final shift: 1 LSB) and the blend's two
// products (1 LSB).
constexpr double kRoundedBound = 2.95e-7 + 3.0 / kQ31;

TEST(UnitWaveforms, RoundedTriangleMatchesItsFormula) {
  for (const double rho : {0.01, 0.1, 0.5, 1.0}) {
    const TriangleShape shape = triangle_shape(rho);
    double worst = 0.0;
    std::uint32_t p = 11;
    for (int i = 0; i < 200000; ++i, p = p * 1664525U + 1013904223U) {
      const double got = unit_rounded_triangle_q31(p, shape) / kQ31;
      worst = std::max(worst, std::abs(got - rounded_triangle(p / 4294967296.0, rho)));
    }
    EXPECT_LE(worst, kRoundedBound) << rho;
  }
}

TEST(UnitWaveforms, RoundedTriangleExactAtZeroCrossingsAndPeaks) {
  for (const double rho : {0.05, 0.1, 0.3, 1.0}) {
    const TriangleShape shape = triangle_shape(rho);
    EXPECT_EQ(unit_rounded_triangle_q31(0U, shape), 0) << rho;
    EXPECT_EQ(unit_rounded_triangle_q31(0x40000000U, shape), kQ31Max) << rho;
    EXPECT_EQ(unit_rounded_triangle_q31(0x80000000U, shape), 0) << rho;
    EXPECT_EQ(unit_rounded_triangle_q31(0xC0000000U, shape), -kQ31Max) << rho;
    // Odd and symmetric about the peak, like the sine.
    std::uint32_t p = 5;
    for (int i = 0; i < 10000; ++i, p = p * 1664525U + 1013904223U) {
      ASSERT_EQ(unit_rounded_triangle_q31(0U - p, shape), -unit_rounded_triangle_q31(p, shape));
      ASSERT_EQ(unit_rounded_triangle_q31(0x80000000U - p, shape),
                unit_rounded_triangle_q31(p, shape));
    }
  }
  // ρ = 1 is the sine's shape, within both waveforms' bounds.
  const TriangleShape full = triangle_shape(1.0);
  for (std::uint32_t p = 0; p < 0xFFF00000U; p += 0x00100001U) {
    ASSERT_NEAR(unit_rounded_triangle_q31(p, full) / kQ31, unit_sine_q31(p) / kQ31,
                kRoundedBound + 2.95e-7);
  }
}

ReferenceConfig triangle(float frequency_hz, float rho) {
  ReferenceConfig c;
  c.waveform = Waveform::kTriangle;
  c.amplitude_um = 40.0F;
  c.offset_um = 50.0F;
  c.rest_um = 50.0F;
  c.frequency_hz = frequency_hz;
  c.phase_rad = 0.0F;
  c.ramp_samples = 0;
  c.turnaround_fraction = rho;
  return c;
}

// Over one period at 50 Hz (400 samples) with 10 % of each line turning: the range is the
// 80 µm asked for, the steps never exceed the line velocity's, and the second difference
// never exceeds the blend's peak acceleration, 2π f v / ρ (unit_waveforms.hpp), where the
// sharp triangle's corner needs 4 v T per sample.
TEST(ReferenceGenerator, RoundedTriangleKeepsRangeAndBoundsVelocityAndAcceleration) {
  const double f = 50.0, rho = 0.1, fs = 20000.0, t = 1.0 / fs;
  ReferenceGenerator<F32> g;
  ASSERT_EQ(g.configure(triangle(static_cast<float>(f), static_cast<float>(rho))),
            ReferenceStatus::kOk);
  g.start();
  const double v = 40.0 * 4.0 * f / (1.0 - rho * (1.0 - 2.0 / kPi));  // µm/s on the lines
  const double a = 2.0 * kPi * f * v / rho;                           // µm/s², blend peak
  double lo = 1e9, hi = -1e9, step = 0.0, second = 0.0;
  double previous = g.next(), before = previous;
  for (int n = 1; n <= 400; ++n) {
    const double r = g.next();
    lo = std::min(lo, r);
    hi = std::max(hi, r);
    step = std::max(step, std::abs(r - previous));
    if (n > 1) second = std::max(second, std::abs(r - 2.0 * previous + before));
    before = previous;
    previous = r;
  }
  constexpr double kUlp = 7.7e-6;  // float32 near 90 µm, the generator's last rounding
  // 400 samples a period hit the peak phase exactly (phase 0, increment 2^64/400).
  EXPECT_NEAR(hi, 90.0, kUlp);
  EXPECT_NEAR(lo, 10.0, kUlp);
  EXPECT_LE(step, v * t + 2.0 * kUlp);
  EXPECT_GE(step, 0.999 * v * t);  // the lines do run at v
  EXPECT_LE(second, a * t * t + 4.0 * kUlp);
  EXPECT_LT(a * t * t, 0.05 * 4.0 * v * t);
}

// Q31 against float32 on the rounded triangle: float32 rounds w (½ ulp of 1 times A, 1.2e-6),
// A·w (½ ulp at 40, 1.9e-6), the swing (1.9e-6) and r (½ ulp at 90, 3.8e-6): 8.8e-6 µm; Q31
// adds two half LSBs of 128 µm / 2^31.
TEST(ReferenceGenerator, RoundedTriangleQ31AndFloatAgree) {
  const ReferenceConfig c = triangle(25.0F, 0.2F);
  ReferenceGenerator<F32> f;
  ReferenceGenerator<Q31> q;
  ASSERT_EQ(f.configure(c), ReferenceStatus::kOk);
  ASSERT_EQ(q.configure(c), ReferenceStatus::kOk);
  f.start();
  q.start();
  double worst = 0.0;
  for (int n = 0; n < 800; ++n) {
    const double fv = f.next();
    const double qv = q.next() * 128.0 / kQ31;
    worst = std::max(worst, std::abs(fv - qv));
  }
  EXPECT_LE(worst, 8.8e-6 + 128.0 / kQ31);
}

TEST(ReferenceGenerator, RejectsATurnaroundShareOutsideZeroToOne) {
  ReferenceGenerator<F32> g;
  for (const float rho : {-0.01F, 1.01F}) {
    EXPECT_EQ(g.configure(triangle(10.0F, rho)), ReferenceStatus::kBadTurnaround) << rho;
  }
  EXPECT_EQ(g.configure(triangle(10.0F, NAN)), ReferenceStatus::kNonFinite);
  EXPECT_EQ(g.configure(triangle(10.0F, 1.0F)), ReferenceStatus::kOk);
}

}  // namespace
