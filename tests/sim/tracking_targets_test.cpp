// Issue 5's tracking targets on the built-in scenarios with the generated controllers, in
// float32 and Q31. The bounds are the (from a double-precision reference loop with the
// paper's loop shape), never adjusted to what the runs give. Each run is one 2 s scenario
// (1 s window); the figures go to the test log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "controller_source.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

struct Outcome {
  Metrics f32;
  Metrics q31;
};

// Runs `scenario` (its first case, or the case labelled `case_label`) in both formats; skips
// when this build has no generated design.
std::optional<Outcome> run_both(const std::string& name, const std::string& aw,
                                const std::string& stage = "", const std::string& case_label = "") {
  const Scenario scenario = load_scenario(name);
  ControllerSet controllers;
  try {
    controllers = builtin_controller(scenario.controller);
  } catch (const ScenarioError&) {
    return std::nullopt;
  }
  const std::vector<CaseSpec> cases = scenario_cases(scenario);
  CaseSpec selected = cases.front();
  if (!case_label.empty()) {
    const auto it = std::find_if(cases.begin(), cases.end(),
                                 [&](const CaseSpec& c) { return c.label == case_label; });
    if (it == cases.end()) ADD_FAILURE() << name << " has no case " << case_label;
    if (it != cases.end()) selected = *it;
  }
  Outcome out;
  for (const std::string numeric : {"f32", "q31"}) {
    RunRequest request;
    request.aw = aw;
    request.numeric = numeric;
    request.stage_preset = stage;
    request.keep_trace = false;
    const RunResult r = run_case(scenario, selected, request, controllers);
    std::printf("%s [%s] aw=%s %s stage=%s: e_m %.1f nm, L2 %.1f nm, sat %.4f V%s%s%s\n", name.c_str(),
                selected.label.c_str(), aw.c_str(), numeric.c_str(), r.stage.preset.c_str(), r.metrics.e_m_nm,
                r.metrics.l2_nm, r.metrics.sat_u_m_v, r.metrics.diverged ? ", DIVERGED " : "",
                r.metrics.divergence.c_str(),
                r.metrics.fault.empty() ? "" : (", fault " + r.metrics.fault).c_str());
    (numeric == std::string("f32") ? out.f32 : out.q31) = r.metrics;
  }
  return out;
}

#define RUN_OR_SKIP(var, ...)                                                          \
  const std::optional<Outcome> var##_opt = run_both(__VA_ARGS__);                      \
  if (!var##_opt) GTEST_SKIP() << "no generated controller in firmware/generated yet"; \
  const Outcome& var = *var##_opt

// Issue 5: Q31 within 10 % (or 1 nm) of float32.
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

// Issue 5's Q31-within-10 %-of-f32 rule for table1-5hz on its own, so the targets above guard
// the Q31 table (it latched a saturation fault at t = 10 ms until session 2) while this stays
// a known shortfall: e_m here is set by a few samples where the encoder-driven DAC noise
// crosses σ1 = 0 at the reference minimum, and those events differ between the formats.
TEST(TrackingTargets, TableOneAt5HzQ31MatchesF32) {
  RUN_OR_SKIP(o, "table1-5hz", "robust");
  expect_q31_close(o);
}

TEST(TrackingTargets, TableTwoWithoutAntiwindupDiverges) {
  RUN_OR_SKIP(o, "table2-saturation", "none");
  EXPECT_TRUE(o.f32.diverged);
  EXPECT_TRUE(o.q31.diverged);
}

TEST(TrackingTargets, TableTwoRobustMeetsBoundsAndIsNotWorseThanWp) {
  RUN_OR_SKIP(robust, "table2-saturation", "robust");
  RUN_OR_SKIP(wp, "table2-saturation", "wp");
  for (const auto& [m, w, numeric] :
       {std::tuple{robust.f32, wp.f32, "f32"}, std::tuple{robust.q31, wp.q31, "q31"}}) {
    expect_tracks(m, 1600.0, 400.0, numeric);
    EXPECT_LE(m.sat_u_m_v, 0.08) << numeric;
    EXPECT_FALSE(w.diverged) << numeric;
    // Issue 5: robust must not be worse than W-P by more than 10 % on any index.
    EXPECT_LE(m.e_m_nm, 1.1 * w.e_m_nm) << numeric;
    EXPECT_LE(m.l2_nm, 1.1 * w.l2_nm) << numeric;
    EXPECT_LE(m.sat_u_m_v, 1.1 * w.sat_u_m_v + 1e-4) << numeric;  // 0.1 mV: ~10 DAC LSB
  }
  expect_q31_close(robust);
}

// Issue 5's Q31-within-10 %-of-f32 rule on the scenarios the tests above do not compare: W-P in
// table2-saturation, and the perturbed stages of Figs. 14 and 19 where the loop still holds
// its bounds (the nominal cases of both sweeps are table2-saturation itself). Cases where the
// linear loop is unstable (r0.90, loads of 100 g and more: design.json max_stable_load_g is
// about 85 g) stop on a fault in both formats and have no figure to compare.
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
