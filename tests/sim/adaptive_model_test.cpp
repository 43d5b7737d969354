// AdaptiveModel.*: the adaptive mode's model gain ĝ on the simulated stage (tools/design/
// README.md, "Adaptive internal-model control"), through the whole sim runner as `nanoservo sim
// --aw adaptive` runs it:
//  - on the linear stage (hysteresis off) ĝ settles at the stage's true gain, 1 as identified
//    and 0.85 or 1.2 with --stage-gain, in both formats;
//  - Q31 stays within the Q31-against-f32 rule on table1-50hz and table2-saturation;
//  - bounded: 60 s of table2-saturation with the interference on do not diverge, fault or
//    produce a non-finite value (about 0.4 s of CPU time per format).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "generated_controller.hpp"
#include "report_format_rule.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

struct Gained {
  RunResult f32;
  RunResult q31;
};

// One run per format of `name`'s first case in the adaptive mode.
std::optional<Gained> run_adaptive(Scenario scenario, const std::string& stage, double stage_gain,
                                   bool interference, bool keep_trace) {
  const std::optional<ControllerSet> controllers =
      testing::generated_controller(scenario.controller);
  if (!controllers) return std::nullopt;
  Gained out;
  for (const std::string numeric : {"f32", "q31"}) {
    RunRequest request;
    request.aw = "adaptive";
    request.numeric = numeric;
    request.stage_preset = stage;
    request.stage_gain = stage_gain;
    request.interference = interference;
    request.keep_trace = keep_trace;
    RunResult r = run_case(scenario, scenario_cases(scenario).front(), request, *controllers);
    std::printf(
        "%s %s stage %s gain %.2f: e_m %.1f nm, L2 %.1f nm, ĝ end %.6f (window "
        "%.6f-%.6f)%s\n",
        scenario.name.c_str(), numeric.c_str(), r.stage.preset.c_str(), stage_gain,
        r.metrics.e_m_nm, r.metrics.l2_nm, r.metrics.model_gain_end,
        r.metrics.model_gain_window_min, r.metrics.model_gain_window_max,
        r.metrics.fault.empty() ? "" : (" fault " + r.metrics.fault).c_str());
    (numeric == std::string("f32") ? out.f32 : out.q31) = std::move(r);
  }
  return out;
}

// The last time ĝ was more than 1 % away from `gain`.
double settling_time_s(const RunResult& r, double gain) {
  double last = 0.0;
  for (std::size_t i = 0; i < r.model_gain_trace.size(); ++i) {
    if (std::abs(r.model_gain_trace[i] - gain) > 0.01 * gain) last = r.trace[i].t;
  }
  return last;
}

#define ADAPTIVE_OR_SKIP(var, ...)                                       \
  const std::optional<Gained> var##_opt = run_adaptive(__VA_ARGS__);     \
  if (!var##_opt) NANOSERVO_SKIP_OR_FAIL() << "no generated controller"; \
  const Gained& var = *var##_opt

// ĝ's time constant is at most 1/(μ α) = 2048 samples = 0.102 s (model_gain_estimator.hpp); from
// 1 to within 1 % of 0.85 or 1.2 takes at most ln(0.2 / 0.0085) · 0.102 s = 0.32 s after the
// reference ramp has built up the excitation, which starts it at t = 0. Measured: 0.109 s
// (0.85) and 0.128 s (1.2), in both formats. At the end the estimate sits at the stage's gain to
// 1e-4 (measured 3e-6 f32, 1e-6 q31: the encoder's 1.2 nm and 0.3 nm noise average out).
TEST(AdaptiveModel, ConvergesToTheLinearStageGain) {
  for (const double gain : {0.85, 1.2}) {
    ADAPTIVE_OR_SKIP(o, load_scenario("table1-50hz"), "linear", gain, false, true);
    for (const RunResult* r : {&o.f32, &o.q31}) {
      EXPECT_LE(settling_time_s(*r, gain), 0.32) << r->numeric << " gain " << gain;
      EXPECT_NEAR(r->metrics.model_gain_end, gain, 1e-4 * gain) << r->numeric;
      EXPECT_TRUE(r->metrics.fault.empty()) << r->metrics.fault;
    }
  }
}

// The identified stage with hysteresis off is the model (PlantFrequencyResponse: the ZOH of G
// within 0.05 dB): ĝ stays at 1 to the same 1e-4.
TEST(AdaptiveModel, LinearStageGainIsTheModels) {
  ADAPTIVE_OR_SKIP(o, load_scenario("table1-50hz"), "linear", 1.0, false, false);
  EXPECT_NEAR(o.f32.metrics.model_gain_end, 1.0, 1e-4);
  EXPECT_NEAR(o.q31.metrics.model_gain_end, 1.0, 1e-4);
}

void expect_format_rule(const Gained& o) {
  EXPECT_TRUE(report::apply_format_rule(o.f32.metrics.e_m_nm, o.q31.metrics.e_m_nm).met);
  EXPECT_TRUE(report::apply_format_rule(o.f32.metrics.l2_nm, o.q31.metrics.l2_nm).met);
}

TEST(AdaptiveModel, Q31MatchesF32OnTableOneAt50Hz) {
  ADAPTIVE_OR_SKIP(o, load_scenario("table1-50hz"), "", 1.0, false, false);
  expect_format_rule(o);
}

TEST(AdaptiveModel, Q31MatchesF32OnTableTwo) {
  ADAPTIVE_OR_SKIP(o, load_scenario("table2-saturation"), "", 1.0, false, false);
  expect_format_rule(o);
}

// 60 s of table2-saturation with the interference on: the window is the whole run after t0, and
// the runner's divergence checks (|e| > 20 µm, the position outside [-10, 110] µm) apply to
// every sample. Measured: e_m 3908.8 nm (the interference's pulses), ĝ 0.9935–0.9946, no Q31
// saturation.
TEST(AdaptiveModel, BoundedThroughLongSaturationWithInterference) {
  Scenario s = load_scenario("table2-saturation");
  s.duration_s = 60.0;
  s.tf_s = 59.0;
  ADAPTIVE_OR_SKIP(o, s, "", 1.0, true, false);
  for (const RunResult* r : {&o.f32, &o.q31}) {
    const Metrics& m = r->metrics;
    EXPECT_FALSE(m.diverged) << r->numeric << ": " << m.divergence;
    EXPECT_TRUE(m.fault.empty()) << r->numeric << ": " << m.fault;
    EXPECT_FALSE(m.nonfinite) << r->numeric;
    EXPECT_TRUE(m.model_gain_finite) << r->numeric;
    EXPECT_GE(m.model_gain_window_min, 0.5) << r->numeric;
    EXPECT_LE(m.model_gain_window_max, 1.5) << r->numeric;
    EXPECT_EQ(m.samples, 1200000) << r->numeric;
  }
}

}  // namespace
}  // namespace nanoservo::sim
