// Scenario files: every built-in one parses, and bad ones fail with one message naming the item.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

TEST(Scenario, BuiltinsParseAndAreComplete) {
  const std::vector<std::string> names = builtin_scenario_names();
  for (const std::string expected : {"fig12-50hz", "fig12-5hz", "table1-50hz", "table1-5hz",
                                     "table2-saturation", "fig14-parameters", "fig19-load"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  for (const std::string& name : names) {
    const Scenario s = load_scenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_LE(s.t0_s + s.tf_s, s.duration_s);
  }
}

TEST(Scenario, TableTwoIsTheSaturationCase) {
  const Scenario s = load_scenario("table2-saturation");
  EXPECT_DOUBLE_EQ(s.actuator.sigma2_v, 6.75);
  EXPECT_DOUBLE_EQ(s.actuator.sigma1_v, 0.0);
  EXPECT_EQ(s.stage.preset, "paper");
  EXPECT_TRUE(s.actuator.computation_delay);
  EXPECT_FALSE(s.interference.enabled);
  EXPECT_DOUBLE_EQ(s.t0_s, 1.0);
  EXPECT_DOUBLE_EQ(s.tf_s, 1.0);
}

TEST(Scenario, LoadSweepIsZeroTo200gIn25gSteps) {
  const Scenario s = load_scenario("fig19-load");
  ASSERT_EQ(s.cases.size(), 9U);
  for (std::size_t i = 0; i < s.cases.size(); ++i) {
    EXPECT_DOUBLE_EQ(s.cases[i].load_g, 25.0 * static_cast<double>(i));
  }
  EXPECT_EQ(s.aw_modes, (std::vector<std::string>{"wp", "robust", "adaptive"}));
  EXPECT_DOUBLE_EQ(s.actuator.sigma2_v, 6.75);
}

const char* kMinimal = "name = \"x\"\n";

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "bad.toml");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, MinimalFileUsesDefaults) {
  const Scenario s = parse_scenario(kMinimal, "min.toml");
  EXPECT_DOUBLE_EQ(s.t0_s, 1.0);
  EXPECT_DOUBLE_EQ(s.tf_s, 1.0);
  EXPECT_EQ(s.stage.preset, "paper");
}

TEST(Scenario, UnknownKeysAreRejectedWhereverTheyAre) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "colour = 1\n"), "bad.toml: colour: unknown key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[stage]\npreset = \"paper\"\nmass = 2\n"),
            "bad.toml: [stage] mass: unknown key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"a\"\nload = 3\n"),
            "bad.toml: [case] load: unknown key");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[widow]\nt0_s = 1\n"),
            "bad.toml: widow: unknown key");
}

TEST(Scenario, NegativeDurationsAreRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[run]\nduration_s = -2\n"),
            "bad.toml: [run] duration_s: must be positive, got -2");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[window]\nt0_s = -1\n"),
            "bad.toml: [window] t0_s: must not be negative, got -1");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[window]\ntf_s = 0\n"),
            "bad.toml: [window] tf_s: must be positive, got 0");
}

TEST(Scenario, WindowBeyondTheRunIsRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[run]\nduration_s = 1.5\n"),
            "bad.toml: window: t0_s + tf_s = 2 s lies beyond the run ([run] duration_s = 1.5 s)");
}

TEST(Scenario, ReferenceBeyondTheStrokeIsRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[reference]\namplitude_um = 60\n"),
            "bad.toml: [reference]: reference 50 +- 60 um leaves the stroke [0, 100] um");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[reference]\noffset_um = 60\n"),
            "bad.toml: [reference]: reference 60 +- 50 um leaves the stroke [0, 100] um");
}

TEST(Scenario, WrongTypesAndValuesAreRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[stage]\npreset = \"soft\"\n"),
            "bad.toml: [stage] preset: 'soft' is not one of linear, paper, stress");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[actuator]\nsigma2_v = \"high\"\n"),
            "bad.toml: [actuator] sigma2_v: must be a number");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[actuator]\nsigma2_v = 12.0\n"),
            "bad.toml: [actuator]: saturation bounds must satisfy 0 <= sigma1_v < sigma2_v <= 10 V "
            "(the DAC span), got [0, 12]");
  EXPECT_EQ(error_of("title = \"no name\"\n"),
            "bad.toml: name: missing (a scenario name is required)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "aw_modes = [\"fast\"]\n"),
            "bad.toml: aw_modes: 'fast' is not one of adaptive, none, robust, wp");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"a\"\n[[case]]\nlabel = \"a\"\n"),
            "bad.toml: [case] label: duplicate 'a'");
}

// 1 pm is the finest count (an ideal sensor, fig12-*); a finer one overflows the travel range.
TEST(Scenario, SensorResolutionBelowOnePicometreIsRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\nresolution_nm = 0\n"),
            "bad.toml: [sensor] resolution_nm: must be positive, got 0");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\nresolution_nm = 0.0001\n"),
            "bad.toml: [sensor] resolution_nm: must be at least 0.001 nm (the 32-bit count must "
            "span the travel), got 0.0001");
  EXPECT_DOUBLE_EQ(
      parse_scenario(std::string(kMinimal) + "[sensor]\nresolution_nm = 0.001\n", "ok.toml")
          .sensor.resolution_nm,
      0.001);
}

// The reference's defaults (50 Hz, a 0.25 s ramp) are checked against the file's sample rate
// and window whether or not the file has a [reference] table (they were checked only inside
// it: a [window] t0_s = 0.1 alone ran with the start ramp inside the window).
TEST(Scenario, ReferenceChecksHoldWithoutAReferenceTable) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[window]\nt0_s = 0.1\n"),
            "bad.toml: [reference] ramp_s: the start ramp (0.25 s) must end before the window "
            "([window] t0_s = 0.1 s)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[run]\nsample_rate_hz = 60\n"),
            "bad.toml: [reference] frequency_hz: 50 Hz is above Nyquist ([run] sample_rate_hz = "
            "60 Hz)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[reference]\nramp_s = 1.5\n"),
            "bad.toml: [reference] ramp_s: the start ramp (1.5 s) must end before the window "
            "([window] t0_s = 1 s)");
}

// A run of more than 2^31 samples was accepted and died in the trace's allocation
// ("internal error: std::bad_alloc", exit 3).
TEST(Scenario, RunLengthIsBounded) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[run]\nduration_s = 1e9\n"),
            "bad.toml: [run] duration_s: 1e+09 s at 20000 Hz is 2e+13 samples, more than the "
            "2.14748e+09 a run may have");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[run]\nduration_s = 107374\n"), "");
}

// The label names the case's files: "../x" wrote x-trace.csv beside --out, "a/b" failed in
// the middle of the sweep naming the hidden staging directory.
TEST(Scenario, CaseLabelsMustBeFileNameParts) {
  for (const std::string label : {"../escape", "a/b", ".hidden", "two words", "tab\\t"}) {
    EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"" + label + "\"\n"),
              "bad.toml: [case] label: '" + std::string(label == "tab\\t" ? "tab\t" : label) +
                  "' must be letters, digits, '.', '_' and '-', not starting with '.' (it names "
                  "the case's files)")
        << label;
  }
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"r0.95-damping_x2\"\n"), "");
}

// [stage] load_g was bounded and a [[case]] load_g was not.
TEST(Scenario, CaseLoadIsBoundedLikeTheStageLoad) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"a\"\nload_g = 1e9\n"),
            "bad.toml: [case] load_g: above 1 kg is outside the model");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[[case]]\nlabel = \"a\"\nload_g = 1000\n"), "");
}

// Each of these ran without the fault or disturbance it asked for, and said nothing: a jump
// beyond the 32-bit count (its llround overflowed to nothing), an injection time after the
// run, a sine above Nyquist (a table of zero samples) or with a period too long for a table
// (internal error: vector larger than max_size()). Noise and a disturbance beyond the stroke
// overflowed the encoder's double-to-integer count conversion.
TEST(Scenario, SensorAndDisturbanceValuesTheModelCannotTakeAreRejected) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\njump_at_s = 1.5\njump_nm = 1e300\n"),
            "bad.toml: [sensor] jump_nm: 1e+300 nm is more than the 32-bit count spans "
            "(2.57698e+09 nm)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\njump_at_s = 2\njump_nm = 100\n"),
            "bad.toml: [sensor] jump_at_s: 2 s lies beyond the run ([run] duration_s = 2 s)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\nlost_from_s = 5\n"),
            "bad.toml: [sensor] lost_from_s: 5 s lies beyond the run ([run] duration_s = 2 s)");
  EXPECT_EQ(error_of(std::string(kMinimal) + "[sensor]\nnoise_rms_nm = 1e300\n"),
            "bad.toml: [sensor] noise_rms_nm: must be at most the 100 um stroke (1e5 nm), got "
            "1e+300");
  const std::string sine = std::string(kMinimal) +
                           "[output_disturbance]\nenabled = true\nshape = \"sine\"\n"
                           "amplitude_um = 1\n";
  EXPECT_EQ(error_of(sine + "frequency_hz = 1e6\n"),
            "bad.toml: [output_disturbance] frequency_hz: 1e+06 Hz is above Nyquist ([run] "
            "sample_rate_hz = 20000 Hz)");
  EXPECT_EQ(error_of(sine + "frequency_hz = 1e-300\n"),
            "bad.toml: [output_disturbance] frequency_hz: 1e-300 Hz has a period of 2e+304 "
            "samples, longer than the 1.67772e+07-sample table");
  EXPECT_EQ(error_of(sine + "frequency_hz = 10000\n"), "");
  EXPECT_EQ(error_of(std::string(kMinimal) +
                     "[output_disturbance]\nenabled = true\namplitude_um = -1e300\n"),
            "bad.toml: [output_disturbance] amplitude_um: must be within the 100 um stroke, got "
            "-1e+300");
}

// A directory opens as an empty stream: it read as a file without a name.
TEST(Scenario, ADirectoryIsNotAScenarioFile) {
  const std::string dir = testing::TempDir() + "scenario-dir.toml";
  std::filesystem::create_directories(dir);
  try {
    load_scenario(dir);
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_EQ(std::string(e.what()),
              "scenario file " + dir + ": is a directory, not a scenario file");
  }
}

TEST(Scenario, SyntaxErrorNamesLine) {
  const std::string e = error_of(std::string(kMinimal) + "[run\n");
  EXPECT_EQ(e.rfind("bad.toml:2:", 0), 0U) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
}

TEST(Scenario, UnknownScenarioNameListsTheBuiltins) {
  try {
    load_scenario("table3");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown scenario 'table3'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("table2-saturation"), std::string::npos);
  }
}

}  // namespace
}  // namespace nanoservo::sim
