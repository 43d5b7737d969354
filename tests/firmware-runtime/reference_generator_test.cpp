// Reference generator: unit waveform accuracy, phase-accumulator drift over 10^8 samples of
// virtual time, ramps, Q31/float agreement, configuration checks.
#include "nanoservo/reference/reference_generator.hpp"

#include "reference_checksum.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <type_traits>
#include <vector>

namespace {

using namespace nanoservo;
using namespace nanoservo::reference;

__extension__ typedef unsigned __int128 u128;

constexpr double kTwoPi = 6.283185307179586476925;
constexpr double kPhaseUnit = 1.0 / 4294967296.0;  // 2^-32 period per phase32 LSB

// Documented bound (unit_waveforms.hpp): h²/8 + 2·2^-31, h = 2π/4096.
const double kSineBound = (kTwoPi / 4096.0) * (kTwoPi / 4096.0) / 8.0 + 2.0 / 2147483648.0;

TEST(UnitWaveforms, SineErrorBoundHoldsAndIsTight) {
  double max_error = 0.0;
  // An odd stride visits every table interval at many fractions: 2^22 phases.
  std::uint32_t phase = 12345;
  for (int i = 0; i < (1 << 22); ++i, phase += 1024U * 1023U + 77U) {
    const double got = unit_sine_q31(phase) / 2147483648.0;
    const double want = std::sin(kTwoPi * phase * kPhaseUnit);
    max_error = std::max(max_error, std::abs(got - want));
  }
  EXPECT_LE(max_error, kSineBound);
  // Linear interpolation's midpoint error near the peak is h²/8 = 2.94e-7: the bound is not slack.
  EXPECT_GE(max_error, 0.95 * (kTwoPi / 4096.0) * (kTwoPi / 4096.0) / 8.0);
  std::printf("unit sine max |error| = %.4g (bound %.4g)\n", max_error, kSineBound);
}

TEST(UnitWaveforms, SineSymmetriesAreExact) {
  EXPECT_EQ(unit_sine_q31(0), 0);
  EXPECT_EQ(unit_sine_q31(0x40000000U), kQ31Max);
  EXPECT_EQ(unit_sine_q31(0x80000000U), 0);
  EXPECT_EQ(unit_sine_q31(0xC0000000U), -kQ31Max);
  std::uint32_t p = 1;
  for (int i = 0; i < 100000; ++i, p = p * 1664525U + 1013904223U) {
    ASSERT_EQ(unit_sine_q31(0U - p), -unit_sine_q31(p)) << p;          // odd
    ASSERT_EQ(unit_sine_q31(0x80000000U - p), unit_sine_q31(p)) << p;  // sin(π − x)
  }
}

TEST(UnitWaveforms, TriangleIsExact) {
  std::uint32_t p = 7;
  for (int i = 0; i < 100000; ++i, p = p * 1664525U + 1013904223U) {
    const double x = p * kPhaseUnit;  // period fraction
    const double want = x < 0.25 ? 4 * x : (x < 0.75 ? 2 - 4 * x : 4 * x - 4);
    ASSERT_NEAR(unit_triangle_q31(p) / 2147483648.0, want, 1.0 / 2147483648.0) << p;
  }
  EXPECT_EQ(unit_triangle_q31(0x40000000U), kQ31Max);
  EXPECT_EQ(unit_triangle_q31(0xC0000000U), -kQ31Max - 1);
}

TEST(UnitWaveforms, TableInterpolatesLinearlyAndWraps) {
  const std::int32_t points[] = {0, 1000000, 0, -1000000, 400000};  // n = 5, not a power of two
  // Node i sits at phase i·2^32/5; exactly on a node only for i = 0.
  EXPECT_EQ(unit_table_q31(points, 5, 0), 0);
  for (std::uint32_t i = 0; i < 5; ++i) {
    for (const double f : {0.0, 0.25, 0.5, 0.9}) {
      const double x = (i + f) / 5.0;
      const auto phase = static_cast<std::uint32_t>(std::ceil(x * 4294967296.0));
      const double want = points[i] + f * (points[(i + 1) % 5] - points[i]);
      // Phase rounding (≤ 1 phase LSB) and the 20-bit fraction move the result ≤ 2 units here.
      EXPECT_NEAR(unit_table_q31(points, 5, phase), want, 2.0) << i << " " << f;
    }
  }
}

ReferenceConfig sine_50hz() {
  ReferenceConfig c;
  c.amplitude_um = 50.0F;
  c.offset_um = 50.0F;
  c.rest_um = 50.0F;
  c.frequency_hz = 50.0F;
  c.sample_rate_hz = 20000.0F;
  c.ramp_samples = 0;
  return c;
}

TEST(ReferenceGenerator, AdvanceIsBitIdenticalToStepping) {
  for (const Waveform w : {Waveform::kSine, Waveform::kTriangle}) {
    ReferenceConfig c = sine_50hz();
    c.waveform = w;
    c.frequency_hz = 37.3F;
    c.phase_rad = 1.0F;
    c.ramp_samples = 1000;
    ReferenceGenerator<F32> a;
    ReferenceGenerator<F32> b;
    ReferenceGenerator<Q31> qa;
    ReferenceGenerator<Q31> qb;
    ASSERT_EQ(a.configure(c), ReferenceStatus::kOk);
    ASSERT_EQ(b.configure(c), ReferenceStatus::kOk);
    ASSERT_EQ(qa.configure(c), ReferenceStatus::kOk);
    ASSERT_EQ(qb.configure(c), ReferenceStatus::kOk);
    a.start();
    b.start();
    qa.start();
    qb.start();
    for (int n = 0; n < 1000000; ++n) {
      static_cast<void>(a.next());
      static_cast<void>(qa.next());
    }
    b.advance(1000000);
    qb.advance(1000000);
    EXPECT_EQ(a.phase().phase(), b.phase().phase());
    EXPECT_EQ(qa.phase().phase(), qb.phase().phase());
    EXPECT_EQ(std::bit_cast<std::uint32_t>(a.value()), std::bit_cast<std::uint32_t>(b.value()));
    EXPECT_EQ(qa.value(), qb.value());
    EXPECT_EQ(a.state(), EnvelopeState::kRunning);
  }
}

// next() takes running_value() while the envelope is at its top: it must give value()'s bits
// (the general form with envelope_q31()) in every state, ramps and restarts included.
template <class Format>
void expect_next_equals_value(const ReferenceConfig& c, float rest_um) {
  ReferenceGenerator<Format> g;
  ASSERT_EQ(g.configure(c), ReferenceStatus::kOk);
  if constexpr (std::is_same_v<Format, Q31>) {
    ASSERT_TRUE(g.set_rest(static_cast<std::int32_t>(rest_um / 128.0F * 2147483648.0F)));
  } else {
    ASSERT_TRUE(g.set_rest(rest_um));
  }
  auto bits = [](typename Format::Sample v) {
    if constexpr (std::is_same_v<Format, Q31>) {
      return static_cast<std::uint32_t>(v);
    } else {
      return std::bit_cast<std::uint32_t>(v);
    }
  };
  int running = 0;
  for (int round = 0; round < 2; ++round) {
    g.start();
    for (int n = 0; n < 30000; ++n) {
      if (n == 20000) g.stop();
      running += g.state() == EnvelopeState::kRunning ? 1 : 0;
      const auto want = g.value();
      ASSERT_EQ(bits(g.next()), bits(want)) << "sample " << n << ", round " << round;
    }
  }
  EXPECT_GT(running, 30000);  // the fast path ran
}

TEST(ReferenceGenerator, NextWhileRunningEqualsTheEnvelopeForm) {
  for (const Waveform w : {Waveform::kSine, Waveform::kTriangle}) {
    for (const std::uint32_t ramp : {0U, 1U, 2000U}) {
      ReferenceConfig c = sine_50hz();
      c.waveform = w;
      c.frequency_hz = 37.3F;
      c.ramp_samples = ramp;
      expect_next_equals_value<F32>(c, 3.7F);
      expect_next_equals_value<Q31>(c, 3.7F);
      c.offset_um = 20.0F;  // a negative swing base: offset below rest
      c.amplitude_um = 7.5F;
      expect_next_equals_value<F32>(c, 61.0F);
      expect_next_equals_value<Q31>(c, 61.0F);
    }
  }
}

// Exact phase after N samples for a float frequency f = M·2^-k and integer fs, in 2^-64 periods:
// floor(N·2^64·f/fs) mod 2^64, evaluated in 128-bit integers.
u128 exact_phase(std::uint64_t n, float f, std::uint32_t fs) {
  int exponent = 0;
  const double mantissa = std::frexp(static_cast<double>(f), &exponent);  // f = m·2^e, m in [½,1)
  const auto m24 = static_cast<u128>(std::ldexp(mantissa, 24));
  const int shift = 64 + exponent - 24;  // N·m24·2^shift / fs
  EXPECT_GE(shift, 0);
  EXPECT_LE(shift, 64);
  // Split to stay within 128 bits: (N·m24 / fs)·2^shift + remainder part.
  const u128 numerator = static_cast<u128>(n) * m24;
  const u128 whole = numerator / fs;
  const u128 remainder = numerator % fs;
  return ((whole << shift) + ((remainder << shift) / fs)) & ~std::uint64_t{0};
}

TEST(ReferenceGenerator, PhaseDriftOver1e8SamplesIsWithinTheDocumentedBound) {
  constexpr std::uint64_t kSamples = 100000000;  // 10^8 samples = 5000 s = 1.4 h at 20 kHz
  for (const float f : {50.0F, 5.0F, 37.3F, 1234.567F}) {
    ReferenceConfig c = sine_50hz();
    c.frequency_hz = f;
    ReferenceGenerator<F32> gen;
    ASSERT_EQ(gen.configure(c), ReferenceStatus::kOk);
    gen.start();
    gen.advance(kSamples);
    const auto want = static_cast<std::uint64_t>(exact_phase(kSamples, f, 20000));
    const auto error = static_cast<std::int64_t>(gen.phase().phase() - want);
    const double error_periods = static_cast<double>(error) / 18446744073709551616.0;
    const double bound = static_cast<double>(kSamples) *
                         (2048.0 * static_cast<double>(f) / 20000.0 + 0.5) / 18446744073709551616.0;
    EXPECT_LE(std::abs(error_periods), bound) << f;
    std::printf("f = %g Hz: phase error after 1e8 samples = %.3g periods (bound %.3g)\n",
                static_cast<double>(f), error_periods, bound);
    // The sample itself at n = 10^8 agrees with the exact sine to the waveform bound.
    const double phase = static_cast<double>(want) / 18446744073709551616.0;
    const double expected = 50.0 + 50.0 * std::sin(kTwoPi * phase);
    // float32 r near 100 µm: half an ulp is 3.8e-6 µm; plus the Q31-to-float conversions.
    EXPECT_NEAR(gen.value(), expected, 50.0 * kSineBound + 2e-5) << f;
  }
}

TEST(ReferenceGenerator, FiftyHertzReturnsToTheSameSampleEvery400Samples) {
  // 20000/50 = 400 samples per period; after 10^8 samples (250000 periods) the sample equals
  // the first one, because the accumulated phase error is far below one phase32 LSB.
  ReferenceGenerator<Q31> gen;
  ReferenceConfig c = sine_50hz();
  c.phase_rad = 0.3F;
  ASSERT_EQ(gen.configure(c), ReferenceStatus::kOk);
  gen.start();
  const std::int32_t first = gen.value();
  gen.advance(100000000);
  EXPECT_NEAR(gen.value(), first, 1);
}

TEST(ReferenceGenerator, Q31AndFloatAgree) {
  for (const Waveform w : {Waveform::kSine, Waveform::kTriangle}) {
    ReferenceConfig c = sine_50hz();
    c.waveform = w;
    c.rest_um = 10.0F;
    c.ramp_samples = 300;
    ReferenceGenerator<F32> f;
    ReferenceGenerator<Q31> q;
    ASSERT_EQ(f.configure(c), ReferenceStatus::kOk);
    ASSERT_EQ(q.configure(c), ReferenceStatus::kOk);
    f.start();
    q.start();
    double max_diff = 0.0;
    for (int n = 0; n < 2000; ++n) {
      const double fv = f.next();
      const double qv = q.next() * 128.0 / 2147483648.0;
      max_diff = std::max(max_diff, std::abs(fv - qv));
    }
    // float32 near 100 µm: ulp 7.6e-6 µm, a few roundings; Q31 LSB 6e-8 µm.
    EXPECT_LT(max_diff, 3e-5) << static_cast<int>(w);
  }
}

TEST(ReferenceGenerator, RampsStartAtRestAndReturnToRestExactly) {
  ReferenceConfig c = sine_50hz();
  c.rest_um = 20.0F;  // e.g. where the stage was when arming
  c.phase_rad = 0.7F;
  c.ramp_samples = 2000;
  ReferenceGenerator<F32> gen;
  ReferenceGenerator<Q31> q31;
  ASSERT_EQ(gen.configure(c), ReferenceStatus::kOk);
  ASSERT_EQ(q31.configure(c), ReferenceStatus::kOk);
  EXPECT_EQ(gen.next(), 20.0F);  // stopped: rest
  gen.start();
  q31.start();
  EXPECT_EQ(gen.state(), EnvelopeState::kRampingUp);
  const std::int32_t q31_rest = q31.value();
  float previous = gen.next();
  static_cast<void>(q31.next());
  EXPECT_EQ(previous, 20.0F);      // envelope 0 at the first ramp sample
  EXPECT_EQ(q31_rest, 335544320);  // 20/128·2^31 exactly
  // Largest per-sample change: the oscillation's slope A·2πf/fs plus the ramp's
  // (|offset − rest| + A)/ramp_samples.
  const double max_step = 50.0 * kTwoPi * 50.0 / 20000.0 + (30.0 + 50.0) / 2000.0;
  double largest = 0.0;
  for (int n = 1; n < 6000; ++n) {
    const float r = gen.next();
    static_cast<void>(q31.next());
    largest = std::max(largest, static_cast<double>(std::abs(r - previous)));
    previous = r;
    if (n == 1999) {
      EXPECT_EQ(gen.state(), EnvelopeState::kRunning);
    }
  }
  EXPECT_LE(largest, max_step * 1.001);
  gen.stop();
  q31.stop();
  EXPECT_EQ(gen.state(), EnvelopeState::kRampingDown);
  for (int n = 0; n < 2000; ++n) {
    const float r = gen.next();
    static_cast<void>(q31.next());
    ASSERT_LE(std::abs(r - previous), max_step * 1.001);
    previous = r;
  }
  EXPECT_EQ(gen.state(), EnvelopeState::kStopped);
  EXPECT_EQ(gen.next(), 20.0F);
  EXPECT_EQ(q31.next(), q31_rest);
}

TEST(ReferenceGenerator, StopDuringStartRampReversesWithoutAJump) {
  ReferenceConfig c = sine_50hz();
  c.ramp_samples = 1000;
  ReferenceGenerator<Q31> gen;
  ASSERT_EQ(gen.configure(c), ReferenceStatus::kOk);
  gen.start();
  gen.advance(400);
  const std::int32_t envelope = gen.envelope_q31();
  gen.stop();
  EXPECT_EQ(gen.envelope_q31(), envelope);
  gen.advance(400);
  EXPECT_EQ(gen.state(), EnvelopeState::kStopped);
  gen.start();  // from stopped: phase restarts at φ
  EXPECT_EQ(gen.phase().phase(), 0U);
}

TEST(ReferenceGenerator, PeriodicTableScan) {
  // A 4-point sawtooth-like AFM line: -1, -1/3, 1/3, 1 (in Q31 units).
  const std::int32_t table[] = {-2147483647, -715827882, 715827882, 2147483647};
  ReferenceConfig c = sine_50hz();
  c.waveform = Waveform::kTable;
  c.frequency_hz = 10.0F;  // 2000 samples per line
  ReferenceGenerator<F32> gen;
  ASSERT_EQ(gen.configure(c, table), ReferenceStatus::kOk);
  gen.start();
  EXPECT_NEAR(gen.value(), 0.0F, 1e-5F);  // 50 − 50
  gen.advance(500);                       // quarter period: node 1
  EXPECT_NEAR(gen.value(), 50.0F - 50.0F / 3.0F, 1e-4F);
  gen.advance(250);  // halfway between nodes 1 and 2
  EXPECT_NEAR(gen.value(), 50.0F, 1e-4F);
  gen.advance(1250);  // full period
  EXPECT_NEAR(gen.value(), 0.0F, 1e-5F);
}

TEST(ReferenceGenerator, RejectsBadConfigurationsAndKeepsTheOldOne) {
  ReferenceGenerator<Q31> gen;
  ASSERT_EQ(gen.configure(sine_50hz()), ReferenceStatus::kOk);
  const auto before = gen.phase().increment();
  ReferenceConfig c = sine_50hz();
  c.frequency_hz = std::nanf("");
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kNonFinite);
  c = sine_50hz();
  c.frequency_hz = 10001.0F;
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kBadFrequency);
  c.frequency_hz = -1.0F;
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kBadFrequency);
  c = sine_50hz();
  c.sample_rate_hz = 0.0F;
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kBadSampleRate);
  c = sine_50hz();
  c.amplitude_um = 80.0F;  // 50 + 80 > 128 µm full scale
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kOutOfFullScale);
  c = sine_50hz();
  c.waveform = Waveform::kTable;
  EXPECT_EQ(gen.configure(c), ReferenceStatus::kBadTable);
  EXPECT_EQ(gen.phase().increment(), before);
  // The float build has no full scale: the same amplitude is fine there.
  ReferenceGenerator<F32> f32;
  c = sine_50hz();
  c.amplitude_um = 80.0F;
  EXPECT_EQ(f32.configure(c), ReferenceStatus::kOk);
}

// A finite phase offset of any size is accepted (check() asks only for finiteness), so its
// reduction modulo one period must be defined for all of them: from 2^52 periods on the double
// φ/(2π) is a whole number, phase 0. The reduction converted φ/(2π) to int64, which overflows
// beyond 2^63 periods (undefined; x86-64 then started the sine half a period off for -1e30).
TEST(ReferenceGenerator, HugePhaseOffsetsAreWholePeriods) {
  for (const float phase : {1.0e30F, -1.0e30F, 3.0e38F, -3.0e38F, 1.0e19F, -1.0e19F, 1.0e17F}) {
    ReferenceConfig c = sine_50hz();
    c.phase_rad = phase;
    ReferenceGenerator<F32> f32;
    ReferenceGenerator<Q31> q31;
    ASSERT_EQ(f32.configure(c), ReferenceStatus::kOk) << phase;
    ASSERT_EQ(q31.configure(c), ReferenceStatus::kOk) << phase;
    EXPECT_EQ(f32.phase().phase(), 0U) << phase;
    EXPECT_EQ(q31.phase().phase(), 0U) << phase;
  }
  // Below 2^52 periods the fraction is kept, also for negative offsets: -π/2 is 3/4 period.
  ReferenceConfig c = sine_50hz();
  c.phase_rad = static_cast<float>(-kTwoPi / 4.0);
  ReferenceGenerator<F32> gen;
  ASSERT_EQ(gen.configure(c), ReferenceStatus::kOk);
  EXPECT_NEAR(static_cast<double>(gen.phase().phase()) / 18446744073709551616.0, 0.75, 1e-7);
}

}  // namespace

namespace {

// Determinism: the same sequences evaluated by the compiler's constant evaluator (the C++
// abstract machine, exact IEEE float semantics) and by the optimized run-time code. Equal
// CRC-32s mean the optimizer changed no bit, in float32 (with -ffp-contract=off) and in Q31.
// mcu_compile_check.cpp asserts the same CRCs from arm-none-eabi-g++'s constant evaluator,
// which also generates the sine table the MCUs use.
TEST(ReferenceDeterminism, RunTimeEqualsCompileTimeEvaluation) {
  constexpr std::uint32_t kF32 = nanoservo::test::reference_crc<F32>(1500);
  constexpr std::uint32_t kQ31 = nanoservo::test::reference_crc<Q31>(1500);
  static_assert(kF32 == nanoservo::test::kReferenceCrcF32);
  static_assert(kQ31 == nanoservo::test::kReferenceCrcQ31);
  volatile std::uint32_t samples = 1500;  // keeps the run-time evaluation at run time
  EXPECT_EQ(nanoservo::test::reference_crc<F32>(samples), kF32);
  EXPECT_EQ(nanoservo::test::reference_crc<Q31>(samples), kQ31);
  std::printf("reference CRC-32 over 1500 samples: f32 %08x, q31 %08x\n", kF32, kQ31);
}

}  // namespace
