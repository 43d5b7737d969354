// Table I with the multi-mode internal model (tools/design/README.md, "Multi-mode
// internal model"), float32 and Q31, against the single-model runs of the same scenarios.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include "nanoservo/testing/pinned_figures.hpp"
#include "scenario_runs.hpp"

namespace nanoservo::sim {
namespace {

using testing::Outcome;

void expect_pinned(const Metrics& m, const pinned::Indices& pin, const char* numeric) {
  std::printf("%s: e_m %.6g nm, L2 %.6g nm, sat %.6g V\n", numeric, m.e_m_nm, m.l2_nm, m.sat_u_m_v);
  EXPECT_NEAR(m.e_m_nm, pin.e_m_nm, pinned::kRelative * pin.e_m_nm) << numeric;
  EXPECT_NEAR(m.l2_nm, pin.l2_nm, pinned::kRelative * pin.l2_nm) << numeric;
  EXPECT_NEAR(m.sat_u_m_v, pin.sat_u_m_v, pinned::kRelative * pin.sat_u_m_v) << numeric;
}

void expect_clean(const Metrics& m, const char* numeric) {
  EXPECT_FALSE(m.diverged) << numeric << ": " << m.divergence;
  EXPECT_TRUE(m.fault.empty()) << numeric << ": " << m.fault;
}

// Median and its standard error (1.2533·σ/√n for a normal sample) of one index over runs.
struct MedianAndError {
  double median = 0.0;
  double error = 0.0;
};
MedianAndError median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  MedianAndError m;
  m.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  double mean = 0.0;
  for (const double x : v) mean += x / static_cast<double>(n);
  double variance = 0.0;
  for (const double x : v) variance += (x - mean) * (x - mean) / static_cast<double>(n - 1);
  m.error = 1.2533 * std::sqrt(variance / static_cast<double>(n));
  return m;
}

// "No worse" at 5 Hz within the noise: the harmonic model's median over the seeds is not above
// the single model's by more than twice the standard error of the difference.
void expect_no_worse(const std::vector<double>& harmonic, const std::vector<double>& single,
                     const char* what) {
  const MedianAndError h = median_of(harmonic);
  const MedianAndError s = median_of(single);
  const double allowance = 2.0 * std::hypot(h.error, s.error);
  std::printf("%s: harmonic median %.4g (+- %.2g), single %.4g (+- %.2g)\n", what, h.median,
              h.error, s.median, s.error);
  EXPECT_LE(h.median, s.median + allowance) << what;
}

// At 5 Hz the hysteresis harmonics are below 0.5 nm each: both indices are set by the encoder
// and by the clip at σ1 at the reference minimum (TrackingTargets.
// TableOneAt5HzEmOfBothFormatsLiesAtAClippedReferenceMinimum), so the noise seed alone moves
// e_m between 13 and 30 nm for either model. The bounds of table1-5hz hold on every seed, and no
// index is above the single model's beyond the seed-to-seed spread (8 seeds, both formats).
TEST(HarmonicTargets, TableOneAt5HzIsNoWorseThanTheSingleModelWithinTheNoise) {
  Scenario harmonic = load_scenario("table1-5hz-harmonic");
  Scenario single = load_scenario("table1-5hz");
  std::vector<double> e_h[2], e_s[2], l2_h[2], l2_s[2];
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    harmonic.sensor.seed = seed;
    single.sensor.seed = seed;
    const std::optional<Outcome> h = testing::run_both(harmonic, "robust");
    const std::optional<Outcome> s = testing::run_both(single, "robust");
    if (!h || !s) NANOSERVO_SKIP_OR_FAIL() << "no generated controller in firmware/generated";
    int f = 0;
    for (const auto& [m, sm, numeric] :
         {std::tuple{h->f32, s->f32, "f32"}, std::tuple{h->q31, s->q31, "q31"}}) {
      expect_clean(m, numeric);
      EXPECT_LE(m.e_m_nm, 60.0) << numeric << " seed " << seed;
      EXPECT_LE(m.l2_nm, 30.0) << numeric << " seed " << seed;
      e_h[f].push_back(m.e_m_nm);
      e_s[f].push_back(sm.e_m_nm);
      l2_h[f].push_back(m.l2_nm);
      l2_s[f].push_back(sm.l2_nm);
      ++f;
    }
    if (seed == 1) {
      expect_pinned(h->f32, pinned::kTableOneAt5HzHarmonic.f32, "f32");
      expect_pinned(h->q31, pinned::kTableOneAt5HzHarmonic.q31, "q31");
    }
  }
  expect_no_worse(e_h[0], e_s[0], "f32 e_m");
  expect_no_worse(l2_h[0], l2_s[0], "f32 L2");
  expect_no_worse(e_h[1], e_s[1], "q31 e_m");
  expect_no_worse(l2_h[1], l2_s[1], "q31 L2");
}

// At 50 Hz the internal model holds f and its odd harmonics to 9f (paper-50hz-harmonic), where
// the hysteresis leaves its error: Table I's indices fall to e_m <= 100 nm and L2 <= 50 nm,
// twice better than the paper's on both, in both formats. What is left is 11f and 13f.
TEST(HarmonicTargets, TableOneAt50HzMeetsTheHarmonicBoundsInBothFormats) {
  RUN_OR_SKIP(h, "table1-50hz-harmonic", "robust");
  RUN_OR_SKIP(s, "table1-50hz", "robust");
  for (const auto& [m, single, numeric] :
       {std::tuple{h.f32, s.f32, "f32"}, std::tuple{h.q31, s.q31, "q31"}}) {
    expect_clean(m, numeric);
    EXPECT_LE(m.e_m_nm, 100.0) << numeric;
    EXPECT_LE(m.l2_nm, 50.0) << numeric;
    EXPECT_LE(2.0 * m.e_m_nm, 231.8) << numeric << ": the paper's Table I e_m";
    EXPECT_LE(2.0 * m.l2_nm, 141.1) << numeric << ": the paper's Table I L2[e]";
    EXPECT_LT(m.e_m_nm, single.e_m_nm) << numeric;
    EXPECT_EQ(m.sat_u_m_v, 0.0) << numeric;
  }
  EXPECT_LE(std::abs(h.q31.e_m_nm - h.f32.e_m_nm), std::max(1.0, 0.1 * h.f32.e_m_nm));
  expect_pinned(h.f32, pinned::kTableOneAt50HzHarmonic.f32, "f32");
  expect_pinned(h.q31, pinned::kTableOneAt50HzHarmonic.q31, "q31");
}

}  // namespace
}  // namespace nanoservo::sim
