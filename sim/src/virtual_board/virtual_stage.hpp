#pragma once
// The stage behind a virtual board, built as `nanoservo sim` builds a run's (describe_loop,
// scenario_loop.hpp): the scenario's stage, actuator and sensor, with the stage options on top,
// so a virtual board and `nanoservo sim` given the same stage run the same plant (matrices,
// hysteresis and its calibration, DAC bounds, encoder resolution, noise and seed).
#include <cstdint>
#include <optional>
#include <string>

#include "scenario_loop.hpp"

namespace nanoservo::sim {

struct VirtualStageOptions {
  // The scenario whose [stage], [actuator] and [sensor] the board has; the default's are the
  // paper's stage: [0, 10] V, a 1.2 nm encoder with 0.3 nm noise, seed 1.
  std::string scenario = "table1-50hz";
  std::string stage;  // paper | stress | linear; empty: the scenario's
  std::optional<double> load_g;
  std::optional<double> resonance_scale;
  std::optional<double> damping_scale;
  std::optional<std::uint64_t> seed;  // the encoder noise's
  std::string numeric = "f32";        // f32 | q31
};

struct VirtualStage {
  Scenario scenario;
  CaseSpec stage;
  ScenarioLoop loop;  // its plant_setup() is the board's plant
};

// Throws ScenarioError naming the option for a stage describe_loop refuses.
VirtualStage describe_virtual_stage(const VirtualStageOptions& options);

// One line for stderr: what the board is.
std::string describe(const VirtualStage& stage, const VirtualStageOptions& options);

}  // namespace nanoservo::sim
