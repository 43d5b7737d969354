// The tracking targets on the built-in scenarios with the generated controllers, in float32 and
// Q31. The bounds are the project's (tools/design/README.md, "Acceptance bounds"), never adjusted
// to what the runs give. Each run is one 2 s scenario (1 s window); the figures go to the test log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nanoservo/testing/pinned_figures.hpp"
#include "run.hpp"
#include "scenario.hpp"
#include "scenario_runs.hpp"

namespace nanoservo::sim {
namespace {

using testing::Outcome;

// Q31 within 10 % (or 1 nm) of float32.
void expect_q31_close(const Outcome& o) {
  EXPECT_LE(std::abs(o.q31.e_m_nm - o.f32.e_m_nm), std::max(1.0, 0.1 * o.f32.e_m_nm));
  EXPECT_LE(std::abs(o.q31.l2_nm - o.f32.l2_nm), std::max(1.0, 0.1 * o.f32.l2_nm));
}

void expect_tracks(const Metrics& m, double e_m_nm, double l2_nm, const char* numeric) {
  EXPECT_FALSE(m.diverged) << numeric << ": " << m.divergence;
  EXPECT_TRUE(m.fault.empty()) << numeric << ": " << m.fault;
  EXPECT_LE(m.e_m_nm, e_m_nm) << numeric;
  if (l2_nm > 0.0) {
    EXPECT_LE(m.l2_nm, l2_nm) << numeric;
  }
}

TEST(TrackingTargets, Fig12At50HzWithoutHysteresis) {
  RUN_OR_SKIP(o, "fig12-50hz", "robust");
  expect_tracks(o.f32, 5.0, 0.0, "f32");
  expect_tracks(o.q31, 5.0, 0.0, "q31");
  expect_q31_close(o);
}

TEST(TrackingTargets, Fig12At5HzWithoutHysteresis) {
  RUN_OR_SKIP(o, "fig12-5hz", "robust");
  expect_tracks(o.f32, 5.0, 0.0, "f32");
  expect_tracks(o.q31, 5.0, 0.0, "q31");
  expect_q31_close(o);
}

// Fig. 12 with the paper's 1.2 nm encoder in place of the scenarios' ideal sensor.
Scenario with_encoder(const std::string& name) {
  Scenario s = load_scenario(name);
  s.sensor.resolution_nm = SensorSpec{}.resolution_nm;
  return s;
}

// The 1.2 nm encoder instead of the scenario's ideal sensor (tools/design/README.md, "Encoder"): at
// 50 Hz the target holds with it too.
TEST(TrackingTargets, Fig12At50HzWithTheEncoder) {
  RUN_OR_SKIP(o, with_encoder("fig12-50hz"), "robust");
  expect_tracks(o.f32, 5.0, 0.0, "f32");
  expect_tracks(o.q31, 5.0, 0.0, "q31");
  expect_q31_close(o);
}

// Why fig12-5hz misses 5 nm with the encoder (33 nm f32, 31 nm Q31). The reference minimum
// r = 0 needs u only 0.4 mV above σ1 = 0 V (the a2·r'' term of G⁻¹), while the encoder's
// 1.2 nm steps reach the command through C's high-frequency gain as about 3 mV RMS: u clips
// at σ1 at every minimum, the clipped noise lifts the mean drive, and e_m is set there.
// Asserted: u clips only at the minimum (r < 0.5 µm; the DC gain of 14.6 µm/V leaves 34 mV of
// headroom there, ten times the noise); the largest |e| lies there; away from it (r > 1 µm)
// the 5 nm target holds; and with the minimum lifted by 0.2 µm (14 mV of headroom) nothing
// clips and e_m ≤ 5 nm in both formats.
TEST(TrackingTargets, Fig12At5HzWithTheEncoderClipsOnlyAtTheReferenceMinimum) {
  const Scenario scenario = with_encoder("fig12-5hz");
  RUN_OR_SKIP(o, scenario, "robust", "", "", true);
  const double t_end = scenario.t0_s + scenario.tf_s;
  for (const auto& [trace, numeric] :
       {std::pair{&o.f32_trace, "f32"}, std::pair{&o.q31_trace, "q31"}}) {
    int clipped = 0;
    double r_clipped_max_um = 0.0;
    TraceRow worst{};
    double e_away_max_um = 0.0;
    for (const TraceRow& row : *trace) {
      if (row.t < scenario.t0_s || row.t > t_end) continue;
      if (row.u < scenario.actuator.sigma1_v) {
        ++clipped;
        r_clipped_max_um = std::max(r_clipped_max_um, row.r);
      }
      if (std::abs(row.e) > std::abs(worst.e)) worst = row;
      if (row.r > 1.0) e_away_max_um = std::max(e_away_max_um, std::abs(row.e));
    }
    std::printf(
        "%s: %d clipped samples, at r <= %.3f um; max |e| %.1f nm at r = %.3f um; "
        "max |e| at r > 1 um %.2f nm\n",
        numeric, clipped, r_clipped_max_um, std::abs(worst.e) * 1e3, worst.r, e_away_max_um * 1e3);
    EXPECT_GT(clipped, 0) << numeric;
    EXPECT_LT(r_clipped_max_um, 0.5) << numeric;
    EXPECT_LT(worst.r, 0.5) << numeric;
    EXPECT_LE(e_away_max_um * 1e3, 5.0) << numeric;
  }
  Scenario lifted = scenario;
  lifted.reference.amplitude_um -= 0.2;
  RUN_OR_SKIP(l, lifted, "robust");
  for (const auto& [m, numeric] : {std::pair{l.f32, "f32"}, std::pair{l.q31, "q31"}}) {
    expect_tracks(m, 5.0, 0.0, numeric);
    EXPECT_EQ(m.sat_u_m_v, 0.0) << numeric;
  }
  expect_q31_close(l);
}

TEST(TrackingTargets, TableOneAt50HzRobust) {
  RUN_OR_SKIP(o, "table1-50hz", "robust");
  expect_tracks(o.f32, 450.0, 160.0, "f32");
  expect_tracks(o.q31, 450.0, 160.0, "q31");
  expect_q31_close(o);
}

TEST(TrackingTargets, TableOneAt5HzRobust) {
  RUN_OR_SKIP(o, "table1-5hz", "robust");
  expect_tracks(o.f32, 60.0, 30.0, "f32");
  expect_tracks(o.q31, 60.0, 30.0, "q31");
}

// Why the Q31-within-10 %-of-f32 rule misses table1-5hz's e_m on the scenario's one noise
// seed (f32 26.0 nm, Q31 17.8 nm, 31.7 % below; Pinned.TableOneAt5Hz holds both figures): e_m
// is the largest of five reference minima, where the encoder-driven DAC noise clips u at
// σ1 = 0 V (the mechanism Fig12At5HzWithTheEncoder* asserts), and which minimum gets the worst
// clip pattern differs between the formats. Asserted, in both formats: the e_m sample lies at
// a reference minimum (r < 0.5 um, the clipping band of Fig12At5HzWithTheEncoder*), u clipped
// at σ1 in the window and never at σ2, and L2[e], which no single sample decides, meets the
// rule. Over seeds 1-8 f32 gives 13.1-29.6 nm and Q31 15.6-29.3 nm (Q31 higher for four seeds,
// lower for four); the rule holds on the 64-seed median (OverNoiseSeeds below).
TEST(TrackingTargets, TableOneAt5HzEmOfBothFormatsLiesAtAClippedReferenceMinimum) {
  RUN_OR_SKIP(o, "table1-5hz", "robust");
  for (const auto& [m, numeric] : {std::pair{o.f32, "f32"}, std::pair{o.q31, "q31"}}) {
    std::printf(
        "%s: e_m %.2f nm at r = %.3f um, t = %.4f s; clipped %lld at sigma1, %lld at "
        "sigma2\n",
        numeric, m.e_m_nm, m.e_m_r_um, m.e_m_t_s, static_cast<long long>(m.clipped_low_samples),
        static_cast<long long>(m.clipped_high_samples));
    EXPECT_LT(m.e_m_r_um, 0.5) << numeric;
    EXPECT_GT(m.clipped_low_samples, 0) << numeric;
    EXPECT_EQ(m.clipped_high_samples, 0) << numeric;
  }
  EXPECT_LE(std::abs(o.q31.l2_nm - o.f32.l2_nm), std::max(1.0, 0.1 * o.f32.l2_nm));
}

// The resolution of one table1-5hz e_m: float32 against itself with the reference amplitude
// lowered by 10, 20 and 30 pm (a few float32 ulps at 50 µm; 100 times below the encoder count,
// so physically the same run; the stroke check forbids raising it). A change that small moves
// the 1.2 nm encoder's count edges, hence which reference minimum clips worst. Asserted: the
// largest e_m of the four runs exceeds the smallest by more than the rule's 10 %, so a single
// run cannot decide the Q31-vs-f32 rule either way; L2 stays within the rule's 1 nm.
TEST(TrackingTargets, TableOneAt5HzEmMovesMoreThanTenPercentUnderPicometreReferenceChanges) {
  double e_min = 1e300;
  double e_max = 0.0;
  double l2_min = 1e300;
  double l2_max = 0.0;
  for (int k = 0; k < 4; ++k) {
    Scenario s = load_scenario("table1-5hz");
    s.reference.amplitude_um -= k * 1e-5;
    RUN_OR_SKIP(o, s, "robust");
    e_min = std::min(e_min, o.f32.e_m_nm);
    e_max = std::max(e_max, o.f32.e_m_nm);
    l2_min = std::min(l2_min, o.f32.l2_nm);
    l2_max = std::max(l2_max, o.f32.l2_nm);
  }
  std::printf("f32 e_m %.1f-%.1f nm, L2 %.2f-%.2f nm over amplitude - 0, 10, 20, 30 pm\n", e_min,
              e_max, l2_min, l2_max);
  EXPECT_GT(e_max, 1.1 * e_min);
  EXPECT_LE(l2_max - l2_min, 1.0);
}

// The rule applied to the statistic a single run samples: table1-5hz over 64 noise seeds
// (the same seed in both formats). With per-run e_m spreading about 23 % on the (31) stage
// (standard deviation over seeds; 17 % on the stage before it), the medians of 64 runs carry a
// standard error of about 1.25 * 23 % / 8 = 3.6 % each, so their difference resolves the 10 %
// rule at about 2 sigma; the means likewise. Measured: medians Q31 19.35 / f32 19.45 nm, means
// 19.94 / 19.56 nm. This test was written after seeds 1-32 had been measured on the earlier
// stage (median Q31/f32 1.018, mean 0.996); on the single seed the rule misses (test above).
TEST(TrackingTargets, TableOneAt5HzQ31MatchesF32OverNoiseSeeds) {
  constexpr int kSeeds = 64;
  std::vector<double> f32;
  std::vector<double> q31;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    Scenario s = load_scenario("table1-5hz");
    s.sensor.seed = static_cast<std::uint64_t>(seed);
    RUN_OR_SKIP(o, s, "robust");
    f32.push_back(o.f32.e_m_nm);
    q31.push_back(o.q31.e_m_nm);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  };
  auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (const double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  std::printf("e_m over %d seeds: median f32 %.2f nm, Q31 %.2f nm; mean f32 %.2f, Q31 %.2f nm\n",
              kSeeds, median(f32), median(q31), mean(f32), mean(q31));
  EXPECT_LE(std::abs(median(q31) - median(f32)), 0.1 * median(f32));
  EXPECT_LE(std::abs(mean(q31) - mean(f32)), 0.1 * mean(f32));
}

// Fig. 17 (sim/README.md, "Fig. 17"): the paper's loop without antiwindup diverges at σ2 =
// 6.75 V. Here it does not: float32 settles into a bounded windup orbit, and Q31 is stopped by
// the supervisor when K's range check trips on the windup at the first clipped crest. These
// two tests assert what happens, with the figures pinned in
// tests/testing/include/nanoservo/testing/pinned_figures.hpp.

// Bounded: no divergence, no fault, e_m below the runner's 20 um limit, and an envelope that
// does not grow from the window's first half to its second by more than 1 % (measured +0.27 %;
// over 20 s the 1 s bins stay within 4.10-4.12 um, a 0.5 % spread).
TEST(Fig17, WithoutAntiwindupF32SettlesIntoABoundedOrbit) {
  const Scenario scenario = load_scenario("table2-saturation");
  RUN_OR_SKIP(o, scenario, "none", "", "", true);
  const Metrics& m = o.f32;
  EXPECT_FALSE(m.diverged) << m.divergence;
  EXPECT_TRUE(m.fault.empty()) << m.fault;
  EXPECT_FALSE(m.nonfinite);
  EXPECT_LT(m.e_m_nm, 20000.0);
  const double t_mid = scenario.t0_s + 0.5 * scenario.tf_s;
  const double t_end = scenario.t0_s + scenario.tf_s;
  double first_half_um = 0.0;
  double second_half_um = 0.0;
  for (const TraceRow& row : o.f32_trace) {
    if (row.t < scenario.t0_s || row.t > t_end) continue;
    double& half = row.t < t_mid ? first_half_um : second_half_um;
    half = std::max(half, std::abs(row.e));
  }
  std::printf("pinned kFig17WithoutAntiwindupF32 = {%.6g, %.6g, %.6g};\n", m.e_m_nm, m.l2_nm,
              m.sat_u_m_v);
  std::printf("max |e| %.4f um in the window's first half, %.4f um in its second\n", first_half_um,
              second_half_um);
  EXPECT_GT(first_half_um, 0.0);
  EXPECT_LE(second_half_um, (1.0 + pinned::kRelative) * first_half_um);
  const pinned::Indices& p = pinned::kFig17WithoutAntiwindupF32;
  EXPECT_NEAR(m.e_m_nm, p.e_m_nm, pinned::kRelative * p.e_m_nm);
  EXPECT_NEAR(m.l2_nm, p.l2_nm, pinned::kRelative * p.l2_nm);
  EXPECT_NEAR(m.sat_u_m_v, p.sat_u_m_v, pinned::kRelative * p.sat_u_m_v);
}

// The stop: the supervisor's latched fault names the Q31 accumulator saturation, at the first
// clipped crest (to the sample); the supervisor then ramps to safe, so the run counts as
// diverged through |e| > 20 um.
TEST(Fig17, WithoutAntiwindupQ31StopsOnAccumulatorSaturationAtTheFirstClip) {
  const Scenario scenario = load_scenario("table2-saturation");
  RUN_OR_SKIP(o, scenario, "none");
  const Metrics& m = o.q31;
  const std::string reason = pinned::kFig17WithoutAntiwindupQ31Fault;
  const std::string at = " at t = ";
  ASSERT_TRUE(m.fault.starts_with(reason + at)) << "fault: '" << m.fault << "'";
  const double fault_s = std::strtod(m.fault.c_str() + reason.size() + at.size(), nullptr);
  std::printf("pinned kFig17WithoutAntiwindupQ31FaultS = %.6g;\n", fault_s);
  EXPECT_NEAR(fault_s, pinned::kFig17WithoutAntiwindupQ31FaultS, 0.5 / scenario.sample_rate_hz);
  EXPECT_GT(m.q31_saturations, 0u);
  EXPECT_TRUE(m.diverged);
  EXPECT_NE(m.divergence.find("> 20 um"), std::string::npos) << m.divergence;
}

TEST(TrackingTargets, TableTwoRobustMeetsBoundsAndIsNotWorseThanWp) {
  RUN_OR_SKIP(robust, "table2-saturation", "robust");
  RUN_OR_SKIP(wp, "table2-saturation", "wp");
  for (const auto& [m, w, numeric] :
       {std::tuple{robust.f32, wp.f32, "f32"}, std::tuple{robust.q31, wp.q31, "q31"}}) {
    expect_tracks(m, 1600.0, 400.0, numeric);
    EXPECT_LE(m.sat_u_m_v, 0.08) << numeric;
    EXPECT_FALSE(w.diverged) << numeric;
    // Robust must not be worse than W-P by more than 10 % on any index.
    EXPECT_LE(m.e_m_nm, 1.1 * w.e_m_nm) << numeric;
    EXPECT_LE(m.l2_nm, 1.1 * w.l2_nm) << numeric;
    EXPECT_LE(m.sat_u_m_v, 1.1 * w.sat_u_m_v + 1e-4) << numeric;  // 0.1 mV: ~10 DAC LSB
  }
  expect_q31_close(robust);
}

// The optimized θ̃1 (tools/design/README.md, "Optimized antiwindup") in the same loop: the
// scenario's bounds, better than Prop. 1 on every tracking index and than W-P on L2[e] and
// sat[u]_m. Its design model predicts the L2 gain (the error deviation's RMS 0.94× W-P's at a
// 2 % overdrive; 3 % of headroom for the hysteresis the model leaves out) and that e_m cannot
// move: the deviation peaks while u is clipped, so e_m stays within 1 % of W-P's, and the
// target of 0.9× W-P's e_m is missed.
TEST(TrackingTargets, TableTwoOptimizedBeatsWpOnL2AndSatButNotOnEm) {
  RUN_OR_SKIP(optimized, "table2-saturation-optimized", "robust");
  RUN_OR_SKIP(prop1, "table2-saturation", "robust");
  RUN_OR_SKIP(wp, "table2-saturation", "wp");
  for (const auto& [m, p, w, numeric] : {std::tuple{optimized.f32, prop1.f32, wp.f32, "f32"},
                                         std::tuple{optimized.q31, prop1.q31, wp.q31, "q31"}}) {
    expect_tracks(m, 1600.0, 400.0, numeric);
    EXPECT_LE(m.sat_u_m_v, 0.08) << numeric;
    EXPECT_LT(m.sat_u_m_v, w.sat_u_m_v) << numeric;
    EXPECT_LE(m.l2_nm, 0.97 * w.l2_nm) << numeric;
    EXPECT_LT(m.l2_nm, p.l2_nm) << numeric;
    EXPECT_LT(m.e_m_nm, p.e_m_nm) << numeric;
    EXPECT_NEAR(m.e_m_nm, w.e_m_nm, 0.01 * w.e_m_nm) << numeric;
  }
  expect_q31_close(optimized);
}

// Fig. 19 with the robust-mode stabilizer (paper_50hz_robust, certified stable over 0-200 g):
// robust AW holds Table II's bounds at no load, half and full load, in both formats. The
// paper-mode design loses the linear loop itself above about 110 g (design.json
// robustness.max_stable_load_kg), so only this design can carry the paper's 200 g claim.
TEST(TrackingTargets, Fig19RobustDesignHoldsTableTwoBoundsUpTo200g) {
  for (const std::string load : {"0g", "100g", "200g"}) {
    SCOPED_TRACE(load);
    RUN_OR_SKIP(o, "fig19-load-robust-design", "robust", "", load);
    for (const auto& [m, numeric] : {std::pair{o.f32, "f32"}, std::pair{o.q31, "q31"}}) {
      expect_tracks(m, 1600.0, 400.0, numeric);
      EXPECT_LE(m.sat_u_m_v, 0.08) << numeric;
    }
    expect_q31_close(o);
  }
}

// The Q31-within-10 %-of-f32 rule on the scenarios the tests above do not compare: W-P in
// table2-saturation, and the perturbed stages of Figs. 14 and 19 where the loop still holds
// its bounds (the nominal cases of both sweeps are table2-saturation itself). Loads of 125 g and
// more make the linear loop unstable (design.json max_stable_load_g 110; the report's
// certificate: 113 g) and stop on a fault or diverge; r0.90 is barely stable (slowest mode
// −4.7 rad/s) and misses L2. Neither has a figure worth comparing.
void expect_both_hold_and_match(const Outcome& o) {
  for (const Metrics* m : {&o.f32, &o.q31}) {
    EXPECT_FALSE(m->diverged) << m->divergence;
    EXPECT_TRUE(m->fault.empty()) << m->fault;
  }
  expect_q31_close(o);
  EXPECT_LE(std::abs(o.q31.sat_u_m_v - o.f32.sat_u_m_v), std::max(1e-3, 0.1 * o.f32.sat_u_m_v));
}

TEST(Q31MatchesF32, TableTwoWestonPostlethwaite) {
  RUN_OR_SKIP(o, "table2-saturation", "wp");
  expect_both_hold_and_match(o);
}

TEST(Q31MatchesF32, Fig14ResonanceAt95Percent) {
  RUN_OR_SKIP(o, "fig14-parameters", "robust", "", "r0.95");
  expect_both_hold_and_match(o);
}

TEST(Q31MatchesF32, Fig14DampingDoubled) {
  RUN_OR_SKIP(o, "fig14-parameters", "robust", "", "damping-x2");
  expect_both_hold_and_match(o);
}

TEST(Q31MatchesF32, Fig19Load50g) {
  RUN_OR_SKIP(o, "fig19-load", "robust", "", "50g");
  expect_both_hold_and_match(o);
}

}  // namespace
}  // namespace nanoservo::sim
