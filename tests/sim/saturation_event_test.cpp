// Fig. 17 after one deep saturation event (sim/README.md, "Fig. 17", "After a deep saturation
// event"). At the scenario's sigma2 = 6.75 V the loop without antiwindup settles into a bounded
// 4.11 um orbit. Two events saturate it much deeper: a fast start-up ramp ([reference] ramp_s;
// the scenario's 0.25 s becomes ~19 ms; the firmware's envelope is linear) and a large
// interference pulse ([interference] amplitude_v; 0.5 V becomes 1.6 V). Without antiwindup
// both can end in a supervisor fault, which the runner counts as divergence: the stage moves
// faster than the supervisor's encoder-jump limit, 2000 counts of 1.2 nm per 50 us sample
// (48 mm/s). With W-P or robust AW the same events stay well below that speed and the loop holds.
//
// With the (31) stage (h ahead of the electrical pole) the start-up trips only in a window of
// ramp durations, no longer below a threshold. The windup released at the first clipped crest
// (0.033 s) peaks at 50.19 mm/s for an 18.85-18.9 ms ramp and passes 48 mm/s only for ramps of
// 18.50-19.45 ms (one-sample scan, 17.5-20.5 ms): there the ramp ends just before the first
// 100 um crest, which the loop then meets at full speed and clips. Outside the window it stays
// below: 18.45 ms 47.76, 19.5 ms 47.57, 17.5 ms 37.0, 15 ms 44.05, 6 ms 46.71 (the largest on a
// 0.5 ms scan of 3.5-18 ms), 25 ms 29.50 mm/s. The stage before (31) tripped at every ramp below
// 19.95 ms (15 ms: 56.6 mm/s). Ramps of 2.6 ms and less trip every mode within the ramp itself.
//
// Is that Fig. 17's unbounded oscillation? No. With the supervisor's jump and travel limits
// widened (RunRequest::supervisor), the same loop without antiwindup returns to the 4.11 um
// orbit after the tripping ramp, and under 1.6 V pulses it runs a periodic orbit of constant
// amplitude. What ends these runs is the supervisor stopping a fast but bounded transient.
//
// Measured, f32, paper stage (A = 0.215, B = Gamma = 0.24 /V), shipped paper_50hz, 2 s runs
// unless stated; peak speed = largest sample-to-sample step of the true position * 20 kHz:
//   scenario ramp 0.25 s: none 4112.2 nm (23.2 mm/s)
//   ramp 18.9 ms: none encoder jump at 0.03305 s (50.03-50.21 mm/s over noise seeds 1-8);
//     widened: |e| 16.0 um, then 4.100-4.126 um in each 1 s bin of 20 s;
//     robust 1487.7 nm / 372.4 nm / 0.072 V (16.44 mm/s), W-P 1465.0 nm / 366.7 nm / 0.082 V
//     (17.54 mm/s)
//   ramp 2 ms: none, robust, W-P trip at 0.0105 s (69.7-70.3 mm/s)
//   pulse 1.2 V: none 43.30 mm/s, holds (15.80 um); 1.44 V holds (47.97 mm/s), 1.445 V trips
//     (48.02 mm/s, third pulse); 1.5 V: 48.96 mm/s, trips at 0.51285 s
//   pulse 1.6 V: none 50.82 mm/s, trips at 0.5128 s (the first pulse); widened: 19.98-20.02 um
//     in each 1 s bin of 20 s; robust 12.57 um, W-P 11.59 um (peak 33.2, 34.0 mm/s)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "report_depth_sweep.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

// The divergence limit (|e| > 20 um after t0).
constexpr double kDivergenceLimitNm = 20000.0;

// The supervisor's encoder-jump limit as a stage speed, from its defaults (1.2 nm counts, the
// scenario's encoder, 20 kHz): 2000 counts * 1.2 nm * 20 kHz = 48 mm/s.
double encoder_jump_limit_mm_per_s(double sample_rate_hz) {
  const supervisor::SupervisorConfig defaults;
  return static_cast<double>(defaults.max_encoder_step_counts) *
         supervisor::SupervisorConfig::kDefaultCountNm * 1e-9 * sample_rate_hz * 1e3;
}

struct Event {
  double ramp_s = 0.0;          // 0: the scenario's 0.25 s
  double interference_v = 0.0;  // 0: no interference
};

RunResult run_event(const std::string& aw, const Event& event, bool widened = false,
                    bool keep_trace = false, Scenario* adjusted = nullptr) {
  Scenario scenario = adjusted != nullptr ? *adjusted : load_scenario("table2-saturation");
  if (event.ramp_s > 0.0) scenario.reference.ramp_s = event.ramp_s;
  RunRequest request;
  request.aw = aw;
  request.keep_trace = keep_trace;
  if (event.interference_v > 0.0) {
    request.interference = true;
    scenario.interference.amplitude_v = event.interference_v;
  }
  if (widened) request.supervisor = report::widened_supervisor();
  RunResult r = run_case(scenario, scenario_cases(scenario).front(), request,
                         builtin_controller(scenario.controller));
  std::printf("ramp %.4f s, pulse %.2f V, aw=%s%s: e_m %.1f nm, L2 %.1f nm, sat %.4f V%s%s%s\n",
              scenario.reference.ramp_s, event.interference_v, aw.c_str(),
              widened ? " (widened supervisor)" : "", r.metrics.e_m_nm, r.metrics.l2_nm,
              r.metrics.sat_u_m_v, r.metrics.diverged ? ", diverged: " : "",
              r.metrics.divergence.c_str(),
              r.metrics.fault.empty() ? "" : (", fault " + r.metrics.fault).c_str());
  return r;
}

bool tripped_encoder_jump(const Metrics& m) {
  return m.fault.rfind("encoder jump", 0) == 0;
}

// The largest stage speed over the trace (true position, sample to sample), mm/s.
double peak_speed_mm_per_s(const RunResult& r, double sample_rate_hz) {
  double step_um = 0.0;
  for (std::size_t k = 1; k < r.trace.size(); ++k) {
    step_um = std::max(step_um, std::abs(r.trace[k].y_true - r.trace[k - 1].y_true));
  }
  return step_um * sample_rate_hz * 1e-3;
}

// max |e| in each whole 1 s bin from `from_s` on, um.
std::vector<double> envelope_per_second(const RunResult& r, double from_s) {
  std::vector<double> bins;
  for (const TraceRow& row : r.trace) {
    if (row.t < from_s) continue;
    const auto bin = static_cast<std::size_t>(std::floor(row.t - from_s));
    if (bin >= bins.size()) bins.resize(bin + 1, 0.0);
    bins[bin] = std::max(bins[bin], std::abs(row.e));
  }
  return bins;
}

// Both shipped headers are checked in (firmware/generated): a missing one is a build defect.
#define REQUIRE_CONTROLLER() \
  ASSERT_NO_THROW((void)builtin_controller("paper_50hz")) << "paper_50hz is not built in"

// Recovery tolerance: after the event the loop must be back on the orbit it runs after the
// scenario's gentle ramp. The slowest closed-loop mode (-79.3 rad/s, design.json) has decayed by
// e^-74 at t0 = 1 s after a ramp that ends by 30 ms, so what is left is the sensor noise: e_m is
// a maximum over noisy samples, and over ramps of 3-250 ms it spreads by 0.15 % (robust
// 1487.1-1489.4 nm, W-P 1464.6-1465.2 nm; none, outside its trip window and widened inside it,
// 4100.2-4117.3 nm: 0.4 %). 1 % is the tolerance.
constexpr double kSameOrbit = 0.01;

// The start-up ramp as the saturation event. The test takes 18.9 ms, the middle of the measured
// trip window (18.50-19.45 ms, 9 samples to either edge) and its fastest point (50.19 mm/s,
// 4.6 % above the limit), so the noise cannot move it out (seeds 1-8: 50.03-50.21 mm/s); and, on
// the holding side, the slower 25 ms (29.50 mm/s, 39 % below) and the faster 15 ms (44.05 mm/s,
// 8 % below; it tripped with the stage before (31)), both back on the default orbit by t0. At
// 18.9 ms robust and W-P ride through (16.4, 17.5 mm/s) and are back on their orbits by t0:
// Table II's bounds for robust, and W-P's own default-ramp figures (its sat[u]_m 0.084 V misses
// the 0.08 V bound at the default ramp too). A 2 ms ramp trips every mode within the ramp
// (69.7-70.3 mm/s): there antiwindup cannot help, the limit bounds the start-up itself.
constexpr double kTrippingRampS = 0.0189;

TEST(SaturationEvent, WithoutAntiwindupAFastStartUpTripsTheEncoderJumpLimitWhereAntiwindupHolds) {
  REQUIRE_CONTROLLER();
  const Metrics none_fast = run_event("none", {kTrippingRampS, 0.0}).metrics;
  EXPECT_TRUE(none_fast.diverged);
  EXPECT_TRUE(tripped_encoder_jump(none_fast)) << none_fast.fault;
  const Metrics none_default = run_event("none", {}).metrics;
  for (const double holding_ramp_s : {0.015, 0.025}) {
    SCOPED_TRACE(holding_ramp_s);
    const Metrics none_holds = run_event("none", {holding_ramp_s, 0.0}).metrics;
    EXPECT_FALSE(none_holds.diverged) << none_holds.divergence;
    EXPECT_TRUE(none_holds.fault.empty()) << none_holds.fault;
    EXPECT_NEAR(none_holds.e_m_nm, none_default.e_m_nm, kSameOrbit * none_default.e_m_nm);
  }

  for (const std::string aw : {"robust", "wp"}) {
    SCOPED_TRACE(aw);
    const Metrics fast = run_event(aw, {kTrippingRampS, 0.0}).metrics;
    const Metrics gentle = run_event(aw, {}).metrics;
    EXPECT_FALSE(fast.diverged) << fast.divergence;
    EXPECT_TRUE(fast.fault.empty()) << fast.fault;
    EXPECT_LE(fast.e_m_nm, 1600.0);  // Table II bounds
    EXPECT_LE(fast.l2_nm, 400.0);
    if (aw == "robust") {
      EXPECT_LE(fast.sat_u_m_v, 0.08);
    }
    EXPECT_NEAR(fast.e_m_nm, gentle.e_m_nm, kSameOrbit * gentle.e_m_nm);
    EXPECT_NEAR(fast.l2_nm, gentle.l2_nm, kSameOrbit * gentle.l2_nm);
  }

  for (const std::string aw : {"none", "robust", "wp"}) {
    SCOPED_TRACE(aw);
    const Metrics too_fast = run_event(aw, {0.002, 0.0}).metrics;
    EXPECT_TRUE(too_fast.diverged);
    EXPECT_TRUE(tripped_encoder_jump(too_fast)) << too_fast.fault;
  }
}

// The same tripping start-up with the supervisor's jump and travel limits widened: the transient
// without antiwindup is real (peak speed above the 48 mm/s the supervisor allows; measured
// 50.19 mm/s, |e| 16.0 um at the first clipped crest), but it decays onto the same 4.11 um orbit.
// 5 s run, envelope per 1 s bin from 1 s (measured 4.100-4.114 um; 4.100-4.126 um in each of 19
// bins of a 20 s run): each bin within kSameOrbit of the default-ramp orbit, so nothing grows.
TEST(SaturationEvent, WithoutAntiwindupTheLoopRecoversFromAFastStartUpOnceTheJumpLimitIsWidened) {
  REQUIRE_CONTROLLER();
  Scenario scenario = load_scenario("table2-saturation");
  scenario.duration_s = 5.0;
  scenario.tf_s = scenario.duration_s - scenario.t0_s;
  const RunResult widened = run_event("none", {kTrippingRampS, 0.0}, true, true, &scenario);
  EXPECT_FALSE(widened.metrics.diverged) << widened.metrics.divergence;
  EXPECT_TRUE(widened.metrics.fault.empty()) << widened.metrics.fault;
  EXPECT_GT(peak_speed_mm_per_s(widened, scenario.sample_rate_hz),
            encoder_jump_limit_mm_per_s(scenario.sample_rate_hz));
  const double orbit_um = run_event("none", {}).metrics.e_m_nm * 1e-3;
  const std::vector<double> bins = envelope_per_second(widened, scenario.t0_s);
  ASSERT_EQ(bins.size(), 4U);
  for (std::size_t i = 0; i < bins.size(); ++i) {
    std::printf("  bin %zu-%zu s: |e| max %.3f um\n", i + 1, i + 2, bins[i]);
    EXPECT_NEAR(bins[i], orbit_um, kSameOrbit * orbit_um) << "bin " << i;
  }
}

// The interference pulse as the saturation event (4 ms raised-cosine pulses at 5 Hz from 0.51 s,
// added ahead of the saturation). `none` holds at 1.44 V and trips at 1.445 V (0.005 V
// resolution; peak speed 47.97 / 48.02 mm/s). The operating points keep at least 5 % of peak
// speed from the limit on either side: 1.2 V (43.30 mm/s, 9.8 % below; 15.80 um orbit) and
// 1.6 V (50.82 mm/s, 5.9 % above; trips at the first pulse, 0.5128 s; 1.5 V would be only 2 %
// above). At 1.6 V robust and W-P hold with 33.2 and 34.0 mm/s. The pulse itself is a
// disturbance Table II's bounds do not cover (robust e_m 12.57 um, W-P 11.59 um): they must stay
// bounded, within 3/4 of the 20 um divergence limit (a 16 % margin on the larger).
constexpr double kTrippingPulseV = 1.6;

TEST(SaturationEvent,
     WithoutAntiwindupAPulseAbove1p45VTripsTheEncoderJumpLimitWhereAntiwindupHolds) {
  REQUIRE_CONTROLLER();
  const Metrics below = run_event("none", {0.0, 1.2}).metrics;
  EXPECT_FALSE(below.diverged) << below.divergence;
  EXPECT_TRUE(below.fault.empty()) << below.fault;
  const Metrics above = run_event("none", {0.0, kTrippingPulseV}).metrics;
  EXPECT_TRUE(above.diverged);
  EXPECT_TRUE(tripped_encoder_jump(above)) << above.fault;
  for (const std::string aw : {"robust", "wp"}) {
    SCOPED_TRACE(aw);
    const Metrics m = run_event(aw, {0.0, kTrippingPulseV}).metrics;
    EXPECT_FALSE(m.diverged) << m.divergence;
    EXPECT_TRUE(m.fault.empty()) << m.fault;
    EXPECT_LT(m.e_m_nm, 0.75 * kDivergenceLimitNm);
  }
}

// 1.6 V pulses with the supervisor's jump and travel limits widened: without antiwindup the
// loop runs a periodic orbit of constant amplitude (measured 19.98-20.02 um in each 1 s bin of a
// 20 s run, 20.00-20.02 um over 5 s), faster than the supervisor allows (50.92 mm/s). Its peak
// sits at the 20 um divergence limit, so the window is moved to [4.95, 5] s, past the last
// pulse crest (4.91 s) and before the next (5.11 s), where the runner's |e| > 20 um stop does
// not end the run; the envelope comes from the trace. Each 1 s bin from 1 s within kSameOrbit
// of the first: no growth.
TEST(SaturationEvent, WithoutAntiwindupPulsesDriveABoundedOrbitOnceTheJumpLimitIsWidened) {
  REQUIRE_CONTROLLER();
  Scenario scenario = load_scenario("table2-saturation");
  scenario.duration_s = 5.0;
  scenario.t0_s = 4.95;
  scenario.tf_s = 0.05;
  const RunResult widened = run_event("none", {0.0, kTrippingPulseV}, true, true, &scenario);
  EXPECT_FALSE(widened.metrics.diverged) << widened.metrics.divergence;
  EXPECT_TRUE(widened.metrics.fault.empty()) << widened.metrics.fault;
  EXPECT_GT(peak_speed_mm_per_s(widened, scenario.sample_rate_hz),
            encoder_jump_limit_mm_per_s(scenario.sample_rate_hz));
  const std::vector<double> bins = envelope_per_second(widened, 1.0);
  ASSERT_EQ(bins.size(), 4U);
  for (std::size_t i = 0; i < bins.size(); ++i) {
    std::printf("  bin %zu-%zu s: |e| max %.3f um\n", i + 1, i + 2, bins[i]);
    EXPECT_NEAR(bins[i], bins.front(), kSameOrbit * bins.front()) << "bin " << i;
  }
}

}  // namespace
}  // namespace nanoservo::sim
