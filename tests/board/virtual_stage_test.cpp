// A virtual board given stage options runs the plant `nanoservo sim` runs for a scenario that
// says the same in its [stage] and [sensor] tables: the closed loop's whole description
// (wire_format.hpp: stage matrices, hysteresis, DAC, encoder and its seed, limits) is the same,
// byte for byte.
#include <gtest/gtest.h>

#include <vector>

#include "nanoservo/closed_loop/wire_format.hpp"
#include "virtual_stage.hpp"

namespace nanoservo::sim {
namespace {

std::vector<std::byte> encoded(const closed_loop::LoopInput& in) {
  std::vector<std::byte> out(closed_loop::kMaxEncodedBytes);
  out.resize(closed_loop::encode(in, out));
  return out;
}

TEST(VirtualStage, IsThePlantSimBuildsForTheSameStage) {
  VirtualStageOptions options;
  options.stage = "linear";
  options.load_g = 50.0;
  options.resonance_scale = 1.1;
  options.damping_scale = 0.8;
  options.seed = 7;
  options.numeric = "q31";
  const VirtualStage board = describe_virtual_stage(options);

  Scenario scenario = load_scenario("table1-50hz");
  scenario.stage.preset = "linear";
  scenario.stage.load_g = 50.0;
  scenario.stage.resonance_scale = 1.1;
  scenario.stage.damping_factor = 0.8;
  scenario.sensor.seed = 7;
  RunRequest request;
  request.numeric = "q31";
  const ScenarioLoop sim = describe_loop(scenario, scenario_cases(scenario).front(), request,
                                         builtin_controller(scenario.controller));
  const std::vector<std::byte> board_bytes = encoded(board.loop.input);
  ASSERT_GT(board_bytes.size(), 0U);
  EXPECT_EQ(board_bytes, encoded(sim.input));
  // And the options changed the stage: the default board is another plant.
  EXPECT_NE(encoded(describe_virtual_stage({}).loop.input), board_bytes);
}

TEST(VirtualStage, RefusesAnUnknownScenarioByName) {
  VirtualStageOptions options;
  options.scenario = "no-such-scenario";
  EXPECT_THROW(describe_virtual_stage(options), ScenarioError);
}

}  // namespace
}  // namespace nanoservo::sim
