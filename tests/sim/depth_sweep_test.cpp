// report.md's "Fig. 17: saturation-depth sweep" (report_depth_sweep.hpp): the onset logic on
// synthetic series, and the sweep's verdicts tied to direct runs of the scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "report_depth_sweep.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::report {
namespace {

std::vector<DepthPoint> points_from(const std::vector<bool>& bounded) {
  std::vector<DepthPoint> points;
  for (std::size_t i = 0; i < bounded.size(); ++i) {
    DepthPoint p;
    p.sigma2_v = 6.5 + 0.01 * static_cast<double>(i);
    p.bounded = bounded[i];
    points.push_back(p);
  }
  return points;
}

TEST(DepthSweep, BracketScansDownFromTheShallowestPoint) {
  // σ2 ascending: index 0 is the deepest saturation.
  const DepthBracket all = depth_bracket(points_from({true, true, true}));
  EXPECT_EQ(all.deepest_bounded, 0);
  EXPECT_EQ(all.first_failed, -1);
  EXPECT_EQ(all.bounded_deeper, 0);

  const DepthBracket onset = depth_bracket(points_from({false, false, true, true}));
  EXPECT_EQ(onset.deepest_bounded, 2);
  EXPECT_EQ(onset.first_failed, 1);
  EXPECT_EQ(onset.bounded_deeper, 0);

  // A ragged onset: bounded again below the first failure.
  const DepthBracket ragged = depth_bracket(points_from({true, false, true, false, true, true}));
  EXPECT_EQ(ragged.deepest_bounded, 4);
  EXPECT_EQ(ragged.first_failed, 3);
  EXPECT_EQ(ragged.bounded_deeper, 2);

  const DepthBracket none = depth_bracket(points_from({false, true, false}));
  EXPECT_EQ(none.deepest_bounded, -1);
  EXPECT_EQ(none.first_failed, 2);
  EXPECT_EQ(none.bounded_deeper, 1);

  const DepthBracket empty = depth_bracket({});
  EXPECT_EQ(empty.deepest_bounded, -1);
  EXPECT_EQ(empty.first_failed, -1);
}

TEST(DepthSweep, GridHoldsTheScenarioDepthExactly) {
  const std::vector<double> grid = depth_grid(6.75);
  ASSERT_EQ(grid.size(), 41U);  // 6.45 ... 6.85 V in 0.01 V steps
  EXPECT_DOUBLE_EQ(grid.front(), 6.45);
  EXPECT_DOUBLE_EQ(grid.back(), 6.85);
  EXPECT_EQ(std::count(grid.begin(), grid.end(), 6.75), 1);
  const std::vector<double> off_grid = depth_grid(6.755);
  ASSERT_EQ(off_grid.size(), 42U);
  EXPECT_TRUE(std::is_sorted(off_grid.begin(), off_grid.end()));
  EXPECT_EQ(std::count(off_grid.begin(), off_grid.end(), 6.755), 1);
}

// A window [1, 2] s sampled at 20 kHz with e = amplitude(t) * sin(2 pi 50 t).
std::vector<TraceRow> synthetic_trace(double growth_per_s) {
  std::vector<TraceRow> trace;
  for (int n = 0; n <= 40000; ++n) {
    TraceRow row{};
    row.t = n / 20000.0;
    row.e = 4.0 * (1.0 + growth_per_s * (row.t - 1.0)) *
            std::sin(2.0 * std::numbers::pi * 50.0 * row.t);
    trace.push_back(row);
  }
  return trace;
}

// The 50 Hz extremes of |e| (t = 0.005 + k / 100 s) fall on the 20 kHz samples, so each half's
// peak is one of them and the only error is the rounding of sin() and t, about 1e-12 um: far
// inside the 1e-6 nm and 0.1 nm tolerances below, which still tell a peak one extreme off
// (1.6 nm away at 4 % per second).
TEST(DepthSweep, EnvelopeGrowthIsTheSecondHalfPeakAgainstTheFirst) {
  EXPECT_NEAR(envelope_growth_nm(synthetic_trace(0.0), 1.0, 1.0), 0.0, 1e-6);
  // 4 % per second on 4 um: the second half's last extreme (t = 1.995 s, 4.1592 um) against the
  // first half's (t = 1.495 s, 4.0792 um).
  EXPECT_NEAR(envelope_growth_nm(synthetic_trace(0.04), 1.0, 1.0), 80.0, 0.1);
  // A trace that stops before the second half cannot show growth.
  std::vector<TraceRow> short_trace = synthetic_trace(0.04);
  short_trace.resize(25000);  // to 1.25 s
  EXPECT_EQ(envelope_growth_nm(short_trace, 1.0, 1.0), 0.0);
}

TEST(DepthSweep, VerdictNamesTheSupervisorFaultAndTheEarlyEnd) {
  RunResult r;
  r.t0_s = 1.0;
  r.tf_s = 1.0;
  r.metrics.simulated_s = 2.0;
  r.metrics.e_m_nm = 4000.0;
  EXPECT_TRUE(judge_depth_run(6.75, r, false).bounded);

  r.metrics.fault = "encoder jump at t = 0.273 s";
  r.metrics.diverged = true;
  r.metrics.divergence = "|e| = 21 um > 20 um at t = 1.0 s";
  const DepthPoint stopped = judge_depth_run(6.6, r, false);
  EXPECT_FALSE(stopped.bounded);
  EXPECT_TRUE(stopped.supervisor_fault);
  EXPECT_EQ(stopped.reason, "supervisor: encoder jump at t = 0.273 s");

  // Widened: a run past the 20 um limit that reaches the window's end is a bounded orbit...
  r.metrics.fault.clear();
  r.trace = synthetic_trace(0.0);
  EXPECT_TRUE(judge_depth_run(6.6, r, true).bounded);
  // ...unless its envelope grows (80 nm: more than 1 % of e_m 4160 nm and the 50 nm noise; a
  // tenth of that growth is not), or it left the position range before the window's end.
  r.metrics.e_m_nm = 4160.0;
  r.trace = synthetic_trace(0.04);
  EXPECT_FALSE(judge_depth_run(6.6, r, true).bounded);
  r.trace = synthetic_trace(0.004);
  EXPECT_TRUE(judge_depth_run(6.6, r, true).bounded);
  r.trace = synthetic_trace(0.0);
  r.metrics.simulated_s = 1.5;
  r.metrics.divergence = "position 111 um outside [-10, 110] um at t = 1.5 s";
  const DepthPoint left = judge_depth_run(6.5, r, true);
  EXPECT_FALSE(left.bounded);
  EXPECT_EQ(left.reason, r.metrics.divergence);

  // A non-finite controller state (found at the run's end, it stops nothing) is no bounded
  // orbit, with or without the widened limits, whatever else the run did.
  RunResult nan_state;
  nan_state.t0_s = 1.0;
  nan_state.tf_s = 1.0;
  nan_state.metrics.simulated_s = 2.0;
  nan_state.metrics.nonfinite = true;
  nan_state.trace = synthetic_trace(0.0);
  for (const bool widened : {false, true}) {
    const DepthPoint p = judge_depth_run(6.6, nan_state, widened);
    EXPECT_FALSE(p.bounded) << widened;
    EXPECT_EQ(p.reason, "non-finite controller state") << widened;
  }
  // Widened, past the 20 um limit but not out of range: still named as non-finite.
  nan_state.metrics.diverged = true;
  nan_state.metrics.divergence = "|e| = 21 um > 20 um at t = 1.0 s";
  EXPECT_EQ(judge_depth_run(6.6, nan_state, true).reason, "non-finite controller state");
}

// The sweep's verdicts against direct runs of the scenario at two grid points, on the shipped
// controller (f32, paper stage, 2 s). Measured: `none` is bounded from 6.85 V down to 6.67 V
// (12.49 um) and from 6.66 V on the supervisor latches "encoder jump" at the first clipped crest
// (0.2732 s) at every grid point; with the supervisor's limits widened the same loop keeps a
// non-growing orbit (envelope growth between the window's halves -0.26 % to +0.92 %, at most
// 8.4 nm) down to 6.48 V (44.5 um) and leaves the position range at the first crest from
// 6.47 V (by 4 nm there: -10.0038 um; 6.46 V: -10.37 um).
TEST(DepthSweep, WithoutAntiwindupTheOnsetIsTheSupervisorStoppingABoundedOrbit) {
  ASSERT_NO_THROW((void)builtin_controller("paper_50hz")) << "paper_50hz is not built in";
  const Scenario base = load_scenario("table2-saturation");
  const ControllerSet controller = builtin_controller(base.controller);
  const std::vector<double> grid = depth_grid(base.actuator.sigma2_v);
  const DepthSeries none = run_depth_series(base, controller, "none", "f32", false, grid);
  const DepthBracket b = depth_bracket(none.points);
  ASSERT_GE(b.deepest_bounded, 0);
  ASSERT_GE(b.first_failed, 0);
  const DepthPoint& held = none.points[static_cast<std::size_t>(b.deepest_bounded)];
  const DepthPoint& onset = none.points[static_cast<std::size_t>(b.first_failed)];
  std::printf("none f32: deepest bounded %.2f V (%.1f nm), first failing %.2f V (%s)\n",
              held.sigma2_v, held.e_m_nm, onset.sigma2_v, onset.reason.c_str());
  // The scenario's depth lies on the bounded side: Fig. 17 does not reproduce there.
  EXPECT_LT(onset.sigma2_v, base.actuator.sigma2_v);
  EXPECT_EQ(b.bounded_deeper, 0);  // a clean onset: every deeper grid point fails

  // Direct runs, built without the sweep's code, agree with its verdicts on both sides.
  const auto direct = [&](double sigma2_v) {
    Scenario s = load_scenario("table2-saturation");
    s.actuator.sigma2_v = sigma2_v;
    RunRequest request;
    request.aw = "none";
    request.keep_trace = false;
    return run_case(s, scenario_cases(s).front(), request, controller).metrics;
  };
  const Metrics at_scenario = direct(base.actuator.sigma2_v);
  EXPECT_FALSE(at_scenario.diverged) << at_scenario.divergence;
  EXPECT_TRUE(at_scenario.fault.empty()) << at_scenario.fault;
  const Metrics at_held = direct(held.sigma2_v);
  EXPECT_FALSE(at_held.diverged) << at_held.divergence;
  EXPECT_DOUBLE_EQ(at_held.e_m_nm, held.e_m_nm);  // the same deterministic run
  const Metrics at_onset = direct(onset.sigma2_v);
  EXPECT_TRUE(at_onset.diverged);
  EXPECT_EQ(at_onset.fault.rfind("encoder jump", 0), 0U) << at_onset.fault;

  // Widened: the loop the supervisor stops at the onset keeps a non-growing orbit deeper.
  const DepthSeries widened = run_depth_series(base, controller, "none", "f32", true, grid);
  const DepthBracket w = depth_bracket(widened.points);
  ASSERT_GE(w.deepest_bounded, 0);
  const DepthPoint& wide_held = widened.points[static_cast<std::size_t>(w.deepest_bounded)];
  std::printf("widened: deepest bounded %.2f V (%.1f nm), first failing %s\n", wide_held.sigma2_v,
              wide_held.e_m_nm,
              w.first_failed < 0
                  ? "none"
                  : widened.points[static_cast<std::size_t>(w.first_failed)].reason.c_str());
  EXPECT_LT(wide_held.sigma2_v, onset.sigma2_v);
  // Where nothing trips, widening the limits changes nothing: the same orbit to the bit.
  EXPECT_DOUBLE_EQ(widened.points[static_cast<std::size_t>(b.deepest_bounded)].e_m_nm, held.e_m_nm);
  // The grid reaches deep enough to show where the widened loop fails too: it leaves the
  // position range (nothing else ends a widened run early).
  ASSERT_GE(w.first_failed, 0);
  EXPECT_EQ(widened.points[static_cast<std::size_t>(w.first_failed)].reason.rfind("position", 0),
            0U);
}

// Robust AW keeps the same loop bounded at every depth of the grid, in f32 and Q31 (measured:
// e_m 7.86 um at 6.45 V in both formats, inside the 20 um limit, no fault).
TEST(DepthSweep, RobustAntiwindupStaysBoundedOverTheWholeGrid) {
  ASSERT_NO_THROW((void)builtin_controller("paper_50hz")) << "paper_50hz is not built in";
  const Scenario base = load_scenario("table2-saturation");
  const ControllerSet controller = builtin_controller(base.controller);
  for (const std::string numeric : {"f32", "q31"}) {
    SCOPED_TRACE(numeric);
    const DepthSeries robust = run_depth_series(base, controller, "robust", numeric, false,
                                                depth_grid(base.actuator.sigma2_v));
    const DepthBracket b = depth_bracket(robust.points);
    std::printf("robust %s: e_m %.1f nm at %.2f V\n", numeric.c_str(), robust.points.front().e_m_nm,
                robust.points.front().sigma2_v);
    EXPECT_EQ(b.first_failed, -1);
    EXPECT_EQ(b.deepest_bounded, 0);
  }
}

}  // namespace
}  // namespace nanoservo::sim::report
