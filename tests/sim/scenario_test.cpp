// Scenario files: every built-in one parses, and bad ones fail with one message naming the item.
#include <gtest/gtest.h>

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

TEST(Scenario, TableTwoIsTheIssuesSaturationCase) {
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
  EXPECT_EQ(s.aw_modes, (std::vector<std::string>{"wp", "robust"}));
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
            "bad.toml: aw_modes: 'fast' is not one of none, robust, wp");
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
