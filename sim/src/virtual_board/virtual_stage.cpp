#include "virtual_stage.hpp"

#include <cmath>
#include <numbers>

#include "nanoservo/config/toml_table_reader.hpp"

namespace nanoservo::sim {

VirtualStage describe_virtual_stage(const VirtualStageOptions& o) {
  VirtualStage v;
  v.scenario = load_scenario(o.scenario);
  if (o.seed) v.scenario.sensor.seed = *o.seed;
  // A sweep scenario's first case, as `nanoservo sim --case` would run it; the options on top.
  v.stage = scenario_cases(v.scenario).front();
  v.stage.label = "virtual-board";
  if (o.load_g) v.stage.load_g = *o.load_g;
  if (o.resonance_scale) v.stage.resonance_scale = *o.resonance_scale;
  if (o.damping_scale) v.stage.damping_factor = *o.damping_scale;
  RunRequest request;
  request.numeric = o.numeric;
  request.stage_preset = o.stage;
  request.keep_trace = false;
  // The controller only completes the description (its blob is not loaded: the board boots
  // without one); the stage does not depend on it.
  const ControllerSet controllers = builtin_controller(v.scenario.controller);
  v.loop = describe_loop(v.scenario, v.stage, request, controllers);
  return v;
}

std::string describe(const VirtualStage& v, const VirtualStageOptions& o) {
  using config::format_number;
  const double resonance_hz =
      std::sqrt(v.loop.physics.natural_frequency_squared()) / (2.0 * std::numbers::pi);
  const closed_loop::LoopInput& in = v.loop.input;
  return "stage " + v.loop.stage_preset + " (of " + v.scenario.name + "), load " +
         format_number(v.stage.load_g) + " g, resonance " + format_number(resonance_hz) +
         " Hz (scale " + format_number(v.stage.resonance_scale) + "), damping scale " +
         format_number(v.stage.damping_factor) + ", actuator [" +
         format_number(in.actuator.dac.sigma1_v) + ", " + format_number(in.actuator.dac.sigma2_v) +
         "] V, encoder " + format_number(in.sensor.encoder.resolution_m * 1e9) + " nm, seed " +
         std::to_string(in.sensor.encoder.noise_seed) + ", " + o.numeric;
}

}  // namespace nanoservo::sim
