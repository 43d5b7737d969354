// Injection generator (reference/injection_generator.hpp): the pulse and sine of the
// simulator's [interference] table within the unit-sine bound, exact delay, period and width,
// bit-exact periodicity, Q31 consistent with F32, and bad configurations rejected by name with
// nothing changed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>

#include "nanoservo/reference/injection_generator.hpp"

namespace {

using namespace nanoservo;
using reference::InjectionConfig;
using reference::InjectionGenerator;
using reference::InjectionShape;
using reference::InjectionStatus;

// unit_waveforms.hpp: |unit_sine − sin| ≤ 2.95e-7; F32 adds the rounding of int→float and of
// the product (2 · 2^-24 relative), Q31 one output LSB of the 32 V full scale.
constexpr double kUnitBound = 2.95e-7;

InjectionConfig table2_pulse() {  // sim/scenarios/table2-saturation.toml [interference]
  InjectionConfig c;
  c.shape = InjectionShape::kPulse;
  c.amplitude_v = 0.5F;
  c.frequency_hz = 5.0F;
  c.width_s = 0.004F;
  c.start_s = 0.5F;
  return c;
}

// The simulator's formula for the same table (sim/src/runner interference_table, before the
// firmware took over): index i within the period, t = i/fs.
double expected(const InjectionConfig& c, std::int64_t n) {
  const double fs = c.sample_rate_hz;
  const auto start = std::llround(static_cast<double>(c.start_s) * fs);
  if (n < start) return 0.0;
  const auto period = std::llround(fs / static_cast<double>(c.frequency_hz));
  const double t = static_cast<double>((n - start) % period) / fs;
  const double a = c.amplitude_v;
  if (c.shape == InjectionShape::kSine) {
    return a * std::sin(2.0 * std::numbers::pi * static_cast<double>(c.frequency_hz) * t);
  }
  const double w = static_cast<double>(c.width_s);
  return t < w ? a * 0.5 * (1.0 - std::cos(2.0 * std::numbers::pi * t / w)) : 0.0;
}

TEST(InjectionGenerator, Table2PulseMatchesTheSimulatorsTable) {
  const InjectionConfig c = table2_pulse();
  InjectionGenerator<F32> f;
  InjectionGenerator<Q31> q;
  ASSERT_EQ(f.configure(c), InjectionStatus::kOk);
  ASSERT_EQ(q.configure(c), InjectionStatus::kOk);
  EXPECT_EQ(f.start_samples(), 10000U);
  EXPECT_EQ(f.period_samples(), 4000U);
  EXPECT_EQ(f.width_samples(), 80U);
  double worst_f = 0, worst_q = 0;
  std::size_t nonzero = 0;
  for (std::int64_t n = 0; n < 30000; ++n) {
    const double e = expected(c, n);
    const float d = f.next();
    const std::int32_t dq = q.next();
    worst_f = std::max(worst_f, std::fabs(static_cast<double>(d) - e));
    worst_q = std::max(worst_q, std::fabs(dq / 2147483648.0 * 32.0 - e));
    if (e == 0.0) {
      ASSERT_EQ(d, 0.0F) << n;  // exact zeros before the start and between pulses
      ASSERT_EQ(dq, 0) << n;
    }
    nonzero += d != 0.0F ? 1U : 0U;
  }
  EXPECT_EQ(nonzero, 5U * 79U);  // 5 pulses in 2.5 s after the start, i = 1 .. 79 each
  EXPECT_LE(worst_f, kUnitBound * 0.5 + 0.5 * 0x1p-23);
  EXPECT_LE(worst_q, kUnitBound * 0.5 + 0.5 * 0x1p-23 + 32.0 / 2147483648.0);
  std::printf("table2 pulse: max |d - d_exact| f32 %.3g V, q31 %.3g V\n", worst_f, worst_q);
}

TEST(InjectionGenerator, SineIsPeriodicAndWithinBound) {
  InjectionConfig c;
  c.shape = InjectionShape::kSine;
  c.amplitude_v = -2.0F;  // a sign is just an amplitude
  c.frequency_hz = 50.0F;
  c.start_s = 0.001F;
  InjectionGenerator<F32> g;
  ASSERT_EQ(g.configure(c), InjectionStatus::kOk);
  std::vector<float> d(2000);
  double worst = 0;
  for (std::int64_t n = 0; n < 2000; ++n) {
    d[static_cast<std::size_t>(n)] = g.next();
    worst = std::max(
        worst, std::fabs(static_cast<double>(d[static_cast<std::size_t>(n)]) - expected(c, n)));
  }
  EXPECT_LE(worst, kUnitBound * 2.0 + 2.0 * 0x1p-23);
  // 400-sample period from sample 20 on: bit-exact repetition (the phase restarts each period).
  for (std::size_t n = 20; n + 400 < d.size(); ++n) ASSERT_EQ(d[n], d[n + 400]) << n;
  g.restart();
  EXPECT_EQ(g.next(), 0.0F);
  for (int n = 1; n < 20; ++n) static_cast<void>(g.next());
  EXPECT_EQ(g.next(), d[20]);
}

TEST(InjectionGenerator, OffInjectsNothing) {
  InjectionGenerator<F32> g;
  EXPECT_FALSE(g.enabled());
  for (int n = 0; n < 100; ++n) EXPECT_EQ(g.next(), 0.0F);
}

TEST(InjectionGenerator, BadConfigurationsAreRejectedAndChangeNothing) {
  struct Case {
    const char* what;
    void (*edit)(InjectionConfig&);
    InjectionStatus status;
  };
  const Case cases[] = {
      {"NaN amplitude", [](InjectionConfig& c) { c.amplitude_v = std::nanf(""); },
       InjectionStatus::kNonFinite},
      {"unknown shape", [](InjectionConfig& c) { c.shape = static_cast<InjectionShape>(7); },
       InjectionStatus::kBadShape},
      {"zero sample rate", [](InjectionConfig& c) { c.sample_rate_hz = 0.0F; },
       InjectionStatus::kBadSampleRate},
      {"above Nyquist", [](InjectionConfig& c) { c.frequency_hz = 15000.0F; },
       InjectionStatus::kBadFrequency},
      {"negative frequency", [](InjectionConfig& c) { c.frequency_hz = -5.0F; },
       InjectionStatus::kBadFrequency},
      {"width beyond the period", [](InjectionConfig& c) { c.width_s = 0.3F; },
       InjectionStatus::kBadWidth},
      {"width below two samples", [](InjectionConfig& c) { c.width_s = 5e-5F; },
       InjectionStatus::kBadWidth},
      {"negative start", [](InjectionConfig& c) { c.start_s = -1.0F; }, InjectionStatus::kBadStart},
  };
  for (const Case& k : cases) {
    InjectionGenerator<F32> g;
    ASSERT_EQ(g.configure(table2_pulse()), InjectionStatus::kOk);
    InjectionConfig bad = table2_pulse();
    k.edit(bad);
    EXPECT_EQ(g.configure(bad), k.status) << k.what;
    EXPECT_EQ(g.config().amplitude_v, 0.5F) << k.what;  // the previous configuration stays
    EXPECT_EQ(g.width_samples(), 80U) << k.what;
  }
  // Q31: the amplitude must stay below the voltage full scale.
  InjectionGenerator<Q31> q;
  InjectionConfig big = table2_pulse();
  big.amplitude_v = 32.0F;
  EXPECT_EQ(q.configure(big), InjectionStatus::kOutOfFullScale);
  big.voltage_full_scale_v = 0.0F;
  EXPECT_EQ(q.configure(big), InjectionStatus::kBadFullScale);
  big.voltage_full_scale_v = 64.0F;
  EXPECT_EQ(q.configure(big), InjectionStatus::kOk);
}

}  // namespace
