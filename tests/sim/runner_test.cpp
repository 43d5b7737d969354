// The runner and the closed loop on the simulated plant, with a fixture integral controller
// whose steady states follow from the stage physics (static gain 14.574 um/V).
#include <gtest/gtest.h>

#include "nanoservo/testing/fixture_controller.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

// A constant 50 um set point after the 0.25 s ramp; sigma2 and extra lines per test.
Scenario set_point(const std::string& extra, const std::string& sensor = "") {
  return parse_scenario(
      "name = \"set-point\"\n[reference]\namplitude_um = 0.0\noffset_um = 50.0\nfrequency_hz = "
      "1.0\n"
      "[stage]\npreset = \"linear\"\n[sensor]\nnoise_rms_nm = 0.0\n" +
          sensor + extra,
      "set-point.toml");
}

RunResult run(const Scenario& s, const std::string& numeric = "f32",
              const std::string& aw = "none") {
  RunRequest r;
  r.aw = aw;
  r.numeric = numeric;
  return run_case(s, scenario_cases(s).front(), r, testing::integral_controller());
}

constexpr double kStaticGainUmPerV = 5.13e5 / 3.52e10 * 1e6;

TEST(Runner, IntegralLoopSettlesToTheEncoderResolution) {
  for (const std::string numeric : {"f32", "q31"}) {
    const RunResult r = run(set_point(""), numeric);
    EXPECT_FALSE(r.metrics.diverged) << numeric;
    // An integrator behind a 1.2 nm quantizer limit-cycles by about one count; the DAC LSB
    // (9.5 uV, 0.14 nm) is finer. Two counts bound it.
    EXPECT_LT(r.metrics.e_m_nm, 2.4) << numeric;
    EXPECT_DOUBLE_EQ(r.metrics.sat_u_m_v, 0.0) << numeric;
    EXPECT_NEAR(r.metrics.simulated_s, 2.0, 1e-12);
    EXPECT_EQ(r.trace.size(), 40000U);
  }
}

TEST(Runner, HysteresisIsRemovedByIntegralActionAtASetPoint) {
  const Scenario s = parse_scenario(
      "name = \"hyst\"\n[reference]\namplitude_um = 0.0\noffset_um = 50.0\nfrequency_hz = 1.0\n"
      "[stage]\npreset = \"paper\"\n[sensor]\nnoise_rms_nm = 0.0\n",
      "hyst.toml");
  const RunResult r = run(s);
  EXPECT_FALSE(r.metrics.diverged);
  EXPECT_LT(r.metrics.e_m_nm, 2.4);
}

TEST(Runner, SaturatedSetPointSettlesAtTheBoundsStaticPosition) {
  // sigma2 = 3 V holds the stage at 3 V * 14.574 um/V = 43.72 um: e = 6.278 um, and the
  // integrator without antiwindup winds up far beyond the bound.
  const RunResult r = run(set_point("[actuator]\nsigma2_v = 3.0\n"));
  EXPECT_FALSE(r.metrics.diverged);
  const double expected_nm = (50.0 - 3.0 * kStaticGainUmPerV) * 1e3;
  EXPECT_NEAR(r.metrics.e_m_nm, expected_nm, 1.0);
  EXPECT_NEAR(r.metrics.l2_nm, expected_nm, 1.0);
  EXPECT_GT(r.metrics.sat_u_m_v, 10.0);
  EXPECT_DOUBLE_EQ(r.metrics.saturated_fraction, 1.0);
}

TEST(Runner, LargeErrorAfterT0CountsAsDivergence) {
  // sigma2 = 1 V reaches 14.6 um: |e| = 35 um > 20 um from t0 on.
  const RunResult r = run(set_point("[actuator]\nsigma2_v = 1.0\n"));
  EXPECT_TRUE(r.metrics.diverged);
  EXPECT_NE(r.metrics.divergence.find("> 20 um at t = 1.0"), std::string::npos)
      << r.metrics.divergence;
  EXPECT_NEAR(r.metrics.simulated_s, 1.0, 1e-3);
}

TEST(Runner, LeavingTheTravelCountsAsDivergence) {
  // A +70 um output disturbance at 1.5 s puts the 50 um set point at 120 um, beyond 110 um.
  const Scenario s =
      set_point("[output_disturbance]\nenabled = true\namplitude_um = 70.0\nstart_s = 1.5\n");
  const RunResult r = run(s);
  EXPECT_TRUE(r.metrics.diverged);
  EXPECT_NE(r.metrics.divergence.find("outside [-10, 110] um at t = 1.5"), std::string::npos)
      << r.metrics.divergence;
}

TEST(Runner, EncoderJumpMovesTheStageByTheJump) {
  // A +1000 nm count jump at 0.5 s: the loop servoes the measured position back to 50 um, so
  // the true stage ends 1000 nm (833 counts of 1.2 nm = 999.6 nm) below the set point.
  const RunResult r = run(set_point("", "jump_at_s = 0.5\njump_nm = 1000.0\n"));
  EXPECT_NEAR(r.metrics.l2_nm, 833 * 1.2, 2.4);
}

TEST(Runner, DeterministicTraces) {
  const Scenario s = parse_scenario(
      "name = \"d\"\n[stage]\npreset = \"paper\"\n[sensor]\nnoise_rms_nm = 0.3\nseed = 7\n"
      "[reference]\nfrequency_hz = 5.0\n",
      "d.toml");
  const RunResult a = run(s);
  const RunResult b = run(s);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (std::size_t i = 0; i < a.trace.size(); ++i) {
    ASSERT_EQ(a.trace[i].y, b.trace[i].y) << i;
    ASSERT_EQ(a.trace[i].u, b.trace[i].u) << i;
  }
}

TEST(Runner, ComputationDelayHoldsTheCodeOneSample) {
  // With the delay, the drive of period n is the command of step n-1.
  const Scenario on = set_point("");
  const Scenario off = set_point("[actuator]\ncomputation_delay = false\n");
  const RunResult a = run(on);
  const RunResult b = run(off);
  for (std::size_t i = 1000; i < 1010; ++i) {
    EXPECT_NEAR(a.trace[i].drive_v, a.trace[i - 1].u_m, 1e-5);  // DAC LSB 9.5 uV
    EXPECT_NEAR(b.trace[i].drive_v, b.trace[i].u_m, 1e-5);
  }
}

TEST(Runner, RejectsMissingFormatAndBadModes) {
  const Scenario s = set_point("");
  ControllerSet only_f32 = testing::integral_controller();
  only_f32.coefficients.has_q31 = false;
  RunRequest r;
  r.numeric = "q31";
  EXPECT_THROW(run_case(s, scenario_cases(s).front(), r, only_f32), ScenarioError);
  r.numeric = "f32";
  r.aw = "fast";
  EXPECT_THROW(run_case(s, scenario_cases(s).front(), r, only_f32), ScenarioError);
}

std::string run_error(const Scenario& s, const std::string& numeric = "f32",
                      bool keep_trace = true) {
  RunRequest r;
  r.aw = "none";
  r.numeric = numeric;
  r.keep_trace = keep_trace;
  try {
    (void)run_case(s, scenario_cases(s).front(), r, testing::integral_controller());
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

// The coefficients are discrete-time and the blob says for which rate; another rate ran them
// as another controller (the table1-50hz design at 10 kHz diverged in 25 ms) without a word.
TEST(Runner, RefusesAControllerDesignedForAnotherSampleRate) {
  const std::string message = run_error(set_point("[run]\nsample_rate_hz = 10000\n"));
  EXPECT_EQ(message,
            "set-point.toml: [run] sample_rate_hz = 10000 Hz, but controller test integral "
            "controller was designed for 20000 Hz");
  EXPECT_EQ(run_error(set_point("[run]\nsample_rate_hz = 20000\n")), "");
}

// A trace of 2^31 samples (274 GB) is refused before the run instead of failing in its
// allocation (internal error, exit 3); without the trace nothing is allocated per sample.
TEST(Runner, RefusesATraceThatCannotFitInMemory) {
  const std::string message = run_error(set_point("[run]\nduration_s = 107374\n"));
  EXPECT_NE(message.find("set-point.toml: [run] duration_s = 107374 s needs a trace of 274.877 GB"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("--no-trace --no-plots"), std::string::npos) << message;
}

// lost_for_s beyond the run is a loss to its end. Its sample count overflowed llround, and the
// signal was never lost.
TEST(Runner, ALossLongerThanTheRunLastsToItsEnd) {
  const RunResult r = run(set_point("", "lost_from_s = 1.5\nlost_for_s = 1e300\n"));
  EXPECT_NE(r.metrics.fault.find("signal lost at t = 1.5"), std::string::npos) << r.metrics.fault;
}

// ServoApp::configure says only which part failed ("status 9"): the message names the table
// and keys, with the part's own reason.
TEST(Runner, AConfigurationTheFirmwareRefusesIsNamedByItsKeys) {
  const std::string pulse = "[interference]\nenabled = true\namplitude_v = ";
  EXPECT_EQ(run_error(set_point(pulse + "1e300\n")),
            "set-point.toml: [interference] amplitude_v, frequency_hz, width_s or start_s does not "
            "fit a float32 (ServoApp::configure, f32)");
  EXPECT_EQ(run_error(set_point(pulse + "40\n")), "");
  EXPECT_EQ(run_error(set_point(pulse + "40\n"), "q31"),
            "set-point.toml: [interference] amplitude_v = 40 V is not below the controller's Q31 "
            "voltage full scale of 32 V (ServoApp::configure, q31)");
  EXPECT_EQ(run_error(set_point("[interference]\nenabled = true\nwidth_s = 1e-9\n")),
            "set-point.toml: [interference] width_s = 1e-09 s: the pulse must be 2 samples to one "
            "period long (ServoApp::configure, f32)");
  Scenario huge_phase = set_point("");
  huge_phase.reference.phase_rad = 1e300;  // finite as a double, not as the firmware's float
  EXPECT_EQ(run_error(huge_phase),
            "set-point.toml: [reference] amplitude_um, offset_um, frequency_hz or phase_rad does "
            "not fit a float32 (ServoApp::configure, f32)");
}

}  // namespace
}  // namespace nanoservo::sim
