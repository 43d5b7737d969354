// Kernel accuracy against a long-double reference over 10^6 samples (white and sinusoidal
// inputs), with the error bounds documented in numeric/section_f32.hpp and section_q31.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <random>
#include <vector>

#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/numeric/section_q31.hpp"
#include "nanoservo/testing/reference_filters.hpp"

namespace nanoservo::numeric {
namespace {

using testing::Injection;
using testing::UniformSection;

constexpr std::size_t kSamples = 1000000;
constexpr double kFs = 20000.0;
constexpr double kPi = 3.14159265358979323846;
constexpr long double kQ31 = 2147483648.0L;

// Resonant second-order low-pass, bilinear, 1 kHz, Q = 2: a typical well-conditioned biquad.
SectionDouble resonant_biquad() {
  const double w = std::tan(kPi * 1000.0 / kFs), q = 2.0;
  const double n = 1.0 + w / q + w * w;
  return {SectionKind::kBiquad,
          {w * w / n, 2 * w * w / n, w * w / n, 2 * (w * w - 1) / n, (1 - w / q + w * w) / n}};
}

// One real pole at z = 1 - 5e-7 with unit DC gain (W1's double pole region,
// tools/design/README.md, "Word length").
SectionDouble slow_pole() {
  return {SectionKind::kDelta1, {0.0, 5e-7, 5e-7, 0.0, 0.0}};
}

// A lightly damped 200 Hz pair in δ form, unit DC gain.
SectionDouble delta_pair() {
  const double w = 2 * kPi * 200.0 / kFs, zeta = 0.05;
  const double r = std::exp(-zeta * w), wd = w * std::sqrt(1 - zeta * zeta);
  const double a1 = -2 * r * std::cos(wd), a2 = r * r;  // z^2 + a1 z + a2
  const double c1 = 2 + a1, c0 = 1 + a1 + a2;           // δ^2 + c1 δ + c0
  return {SectionKind::kDelta2, {0.0, 0.0, c0, c1, c0}};
}

enum class Input { kWhite, kSine };

std::vector<double> make_input(Input kind, double amplitude, std::uint32_t seed) {
  std::vector<double> x(kSamples);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(-amplitude, amplitude);
  for (std::size_t n = 0; n < kSamples; ++n) {
    // Half the amplitude as offset, half as signal: the low-pass sections see DC too.
    const double signal = kind == Input::kWhite
                              ? uniform(rng)
                              : amplitude * std::sin(2 * kPi * 50.0 * static_cast<double>(n) / kFs);
    x[n] = 0.5 * (amplitude + signal);
  }
  return x;
}

struct Measured {
  long double max_error = 0;
  long double rms_error = 0;
  long double bound = 0;
  long double max_output = 0;
};

void report(const char* what, const Measured& m) {
  std::printf("%-40s max|err| %.3Le  rms %.3Le  bound %.3Le  max|y| %.3Lf\n", what, m.max_error,
              m.rms_error, m.bound, m.max_output);
}

// float32 kernel vs the same recursion in long double, and the bound of section_f32.hpp.
Measured run_f32(const SectionDouble& design, const std::vector<double>& input) {
  SectionF32 q;
  EXPECT_EQ(quantize(design, q), QuantizeStatus::kOk);
  const SectionDouble realized = dequantize(q);
  PreparedSectionF32 kernel = prepare(q);
  auto ref = UniformSection<long double>::from(realized);
  Measured m;
  long double max_eps_y = 0, max_eps_1 = 0, max_eps_2 = 0, sum_sq = 0;
  const long double u = std::ldexp(1.0L, -24);
  auto gamma = [u](int k) { return k * u / (1 - k * u); };
  for (double xd : input) {
    const float x = static_cast<float>(xd);
    const long double xl = x;
    // Term magnitudes of this step from the kernel's own (computed) state, as the bound needs.
    const long double s1 = kernel.s1, s2 = kernel.s2, r1 = kernel.r1;
    const float y_k = kernel.p0 * x + kernel.s1;
    const float t_k = ((kernel.s2 + kernel.p1 * x) - kernel.q1 * y_k) + kernel.r1;
    const long double held = kernel.delta ? s1 : 0.0L;
    const bool fast2sum_exact = std::fabs(held) >= std::fabs(static_cast<long double>(t_k));
    max_eps_y =
        std::max(max_eps_y, gamma(2) * (std::fabs(ref.p0 * xl) + std::fabs(s1)) + std::fabs(r1));
    max_eps_1 = std::max(max_eps_1, gamma(4) * (std::fabs(s2) + std::fabs(ref.p1 * xl) +
                                                std::fabs(ref.q1 * y_k) + std::fabs(r1)) +
                                        (fast2sum_exact ? 0 : 2 * u * std::fabs(held)));
    max_eps_2 = std::max(max_eps_2, gamma(3) * (std::fabs(ref.g * s2) + std::fabs(ref.p2 * xl) +
                                                std::fabs(ref.q2 * y_k)));
    const long double y_ref = ref.step(xl);
    const long double err = static_cast<long double>(step_section(kernel, x)) - y_ref;
    m.max_error = std::max(m.max_error, std::fabs(err));
    m.max_output = std::max(m.max_output, std::fabs(y_ref));
    sum_sq += err * err;
  }
  m.rms_error = std::sqrt(sum_sq / static_cast<long double>(input.size()));
  const std::size_t n = input.size();
  m.bound = 1.01L * (max_eps_y * testing::injection_l1(realized, Injection::kOutput, n) +
                     max_eps_1 * testing::injection_l1(realized, Injection::kState1, n) +
                     max_eps_2 * testing::injection_l1(realized, Injection::kState2, n));
  return m;
}

// Q31 kernel vs the exact recursion in long double, and the bound of section_q31.hpp.
template <Q31Rounding kRounding = Q31Rounding::kNearest>
Measured run_q31(const SectionDouble& design, const std::vector<double>& input,
                 long double* mean_error = nullptr) {
  SectionQ31 q;
  EXPECT_EQ(quantize(design, q), QuantizeStatus::kOk);
  const SectionDouble realized = dequantize(q);
  PreparedSectionQ31 kernel = prepare(q);
  auto ref = UniformSection<long double>::from(realized);
  Measured m;
  std::uint32_t saturations = 0;
  long double sum_sq = 0, sum = 0;
  for (double xd : input) {
    const auto x = static_cast<std::int32_t>(std::lround(xd * 2147483648.0));
    const long double y_ref = ref.step(static_cast<long double>(x) / kQ31);
    const long double y = step_section<kRounding>(kernel, x, saturations) / kQ31;
    const long double err = y - y_ref;
    m.max_error = std::max(m.max_error, std::fabs(err));
    m.max_output = std::max(m.max_output, std::fabs(y_ref));
    sum_sq += err * err;
    sum += err;
  }
  EXPECT_EQ(saturations, 0U);
  const auto n = static_cast<long double>(input.size());
  m.rms_error = std::sqrt(sum_sq / n);
  if (mean_error != nullptr) *mean_error = sum / n;
  const long double out_round = std::ldexp(1.0L, kRounding == Q31Rounding::kNearest ? -32 : -31);
  const std::size_t len = input.size();
  if (design.kind == SectionKind::kBiquad) {
    m.bound = out_round + 5 * std::ldexp(1.0L, q.exponent[0] - 60) *
                              testing::injection_l1(realized, Injection::kOutput, len);
  } else {
    m.bound =
        out_round + std::ldexp(1.0L, -58) *
                        (testing::injection_l1(realized, Injection::kOutput, len) +
                         2 * testing::injection_l1(realized, Injection::kState1, len) +
                         (design.kind == SectionKind::kDelta1
                              ? 0  // S2 of a kDelta1 is an exact zero: no error enters
                              : 2 * testing::injection_l1(realized, Injection::kState2, len)));
  }
  return m;
}

// Inputs scaled by the section's l1 gain so that |y| <= 0.5, and |x| <= 0.9: no saturation
// anywhere, in Q31 neither at the input nor in the section.
double safe_amplitude(const SectionDouble& d) {
  return std::min(0.9, 0.5 / static_cast<double>(testing::impulse_l1(d, kSamples)));
}

struct Case {
  const char* name;
  SectionDouble section;
};

class KernelAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(KernelAccuracy, Float32WithinBound) {
  const Case& c = GetParam();
  for (Input kind : {Input::kWhite, Input::kSine}) {
    const Measured m = run_f32(c.section, make_input(kind, safe_amplitude(c.section), 7));
    report(kind == Input::kWhite ? "f32 white" : "f32 sine 50 Hz", m);
    EXPECT_LE(m.max_error, m.bound) << c.name;
    EXPECT_GT(m.max_output, 0.02L) << c.name;  // the input really exercised the section
  }
}

TEST_P(KernelAccuracy, Q31WithinBound) {
  const Case& c = GetParam();
  for (Input kind : {Input::kWhite, Input::kSine}) {
    const Measured m = run_q31(c.section, make_input(kind, safe_amplitude(c.section), 11));
    report(kind == Input::kWhite ? "q31 white" : "q31 sine 50 Hz", m);
    EXPECT_LE(m.max_error, m.bound) << c.name;
    EXPECT_GT(m.max_output, 0.02L) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(Sections, KernelAccuracy,
                         ::testing::Values(Case{"resonant_biquad", resonant_biquad()},
                                           Case{"slow_pole", slow_pole()},
                                           Case{"delta_pair", delta_pair()}),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

// The pole at z = 1 - 5e-7 stays where it was designed, in both formats: 1 - p is stored
// directly, so its relative error is the coefficient rounding (2^-24 float, 2^-31 Q31), and
// the realized section stays stable (0 < c0 < 2) with unit DC gain.
TEST(SlowPole, RealizedPoleKeepsRelativePrecision) {
  const SectionDouble d = slow_pole();
  SectionF32 f;
  SectionQ31 q;
  ASSERT_EQ(quantize(d, f), QuantizeStatus::kOk);
  ASSERT_EQ(quantize(d, q), QuantizeStatus::kOk);
  const double eps_f = dequantize(f).c[2], eps_q = dequantize(q).c[2];
  std::printf("1-p: design 5e-7, float32 %.10e (rel %.2e), Q31 %.12e (rel %.2e)\n", eps_f,
              eps_f / 5e-7 - 1, eps_q, eps_q / 5e-7 - 1);
  EXPECT_LE(std::abs(eps_f / 5e-7 - 1), std::ldexp(1.0, -24));
  EXPECT_LE(std::abs(eps_q / 5e-7 - 1), std::ldexp(1.0, -31));
  // The same pole as a float32 direct-form section p = 1 - 5e-7 loses ~6% of 1 - p.
  const double p_direct = static_cast<double>(static_cast<float>(1.0 - 5e-7));
  std::printf("direct-form float32 1-p: %.4e (rel %.2e)\n", 1 - p_direct,
              (1 - p_direct) / 5e-7 - 1);
  EXPECT_GT(std::abs((1 - p_direct) / 5e-7 - 1), 0.01);
}

// Step response over 10^6 samples (2.5 time constants of 1/c0 = 2e6 samples): both kernels
// follow 1 - (1 - c0)^n, stable and within their bounds.
TEST(SlowPole, StepResponseStaysAccurate) {
  const std::vector<double> step(kSamples, 0.5);
  const Measured mf = run_f32(slow_pole(), step);
  const Measured mq = run_q31(slow_pole(), step);
  report("f32 step into 1-5e-7", mf);
  report("q31 step into 1-5e-7", mq);
  EXPECT_LE(mf.max_error, mf.bound);
  EXPECT_LE(mq.max_error, mq.bound);
  // 0.5 * (1 - (1 - 5e-7)^1e6) = 0.5 * (1 - e^-0.5) = 0.197
  EXPECT_NEAR(static_cast<double>(mf.max_output), 0.5 * (1 - std::exp(-0.5)), 1e-3);
}

// Pairing W1's poles 1 - 2.5e-7 and 1 - 5e-7 in one direct-form biquad (tools/design/README.md,
// "Word length"): float32 a1, a2 put a root outside the unit circle, Q31 with postShift 1 makes it
// an integrator. This is why those poles must be δ sections.
TEST(SlowPole, DirectFormBiquadPairFails) {
  const long double p1 = 1 - 2.5e-7L, p2 = 1 - 5e-7L;
  const SectionDouble d{
      SectionKind::kBiquad,
      {1.0, 0.0, 0.0, static_cast<double>(-(p1 + p2)), static_cast<double>(p1 * p2)}};
  SectionF32 f;
  SectionQ31 q;
  ASSERT_EQ(quantize(d, f), QuantizeStatus::kOk);
  ASSERT_EQ(quantize(d, q), QuantizeStatus::kOk);
  auto largest_root = [](const SectionDouble& s) {
    const long double a1 = s.c[3], a2 = s.c[4];
    const long double disc = a1 * a1 - 4 * a2;
    return disc >= 0 ? (-a1 + std::sqrt(disc)) / 2 : std::sqrt(a2);
  };
  const long double rf = largest_root(dequantize(f)), rq = largest_root(dequantize(q));
  std::printf("largest root: float32 biquad 1%+.3Le, Q31 biquad 1%+.3Le\n", rf - 1, rq - 1);
  EXPECT_GT(rf, 1.0L);
  EXPECT_GE(rq, 1.0L - 1e-9L);
}

// Output rounding vs truncation in Q31 (the only rounding the result keeps: state is wide).
// Truncation biases every section output by -1/2 LSB, which a following section with DC gain
// G multiplies; with a unit-gain slow pole followed by a gain-3 slow pole the expected mean
// error is -2^-32 (1 * 3 + 1); rounding removes it.
TEST(Q31Rounding, NearestRemovesTruncationBias) {
  const SectionDouble first = slow_pole();
  const SectionDouble second{SectionKind::kDelta1, {0.0, 3 * 2e-6, 2e-6, 0.0, 0.0}};
  auto run = [&]<Q31Rounding kR>() {
    SectionQ31 q1, q2;
    EXPECT_EQ(quantize(first, q1), QuantizeStatus::kOk);
    EXPECT_EQ(quantize(second, q2), QuantizeStatus::kOk);
    PreparedSectionQ31 k1 = prepare(q1), k2 = prepare(q2);
    auto r1 = UniformSection<long double>::from(dequantize(q1));
    auto r2 = UniformSection<long double>::from(dequantize(q2));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> uniform(-0.1, 0.1);
    std::uint32_t sat = 0;
    long double sum = 0;
    for (std::size_t n = 0; n < kSamples; ++n) {
      const auto x = static_cast<std::int32_t>(std::lround(uniform(rng) * 2147483648.0));
      const long double ref = r2.step(r1.step(x / kQ31));
      const long double y = step_section<kR>(k2, step_section<kR>(k1, x, sat), sat) / kQ31;
      if (n >= kSamples / 2) sum += y - ref;  // after the bias has propagated
    }
    return sum / static_cast<long double>(kSamples / 2);
  };
  const long double bias_trunc = run.template operator()<Q31Rounding::kTruncate>();
  const long double bias_round = run.template operator()<Q31Rounding::kNearest>();
  const long double lsb = std::ldexp(1.0L, -31);
  std::printf("mean error: truncate %.3Lf LSB, nearest %.3Lf LSB\n", bias_trunc / lsb,
              bias_round / lsb);
  // Section 2 (τ = 5e5 samples) has seen section 1's bias for n samples: its share is
  // 3 (1 - e^(-n/τ)), averaged over n/τ in [1, 2]: 3 (1 - (e^-1 - e^-2)); plus its own -1/2 LSB.
  const long double expected = -0.5L * lsb * (1 + 3 * (1 - (std::exp(-1.0L) - std::exp(-2.0L))));
  EXPECT_NEAR(static_cast<double>(bias_trunc / lsb), static_cast<double>(expected / lsb),
              static_cast<double>(0.1L * std::fabs(expected / lsb)));
  EXPECT_LT(std::fabs(bias_round), std::fabs(bias_trunc) / 10);
}

}  // namespace
}  // namespace nanoservo::numeric
