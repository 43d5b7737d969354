#pragma once
// A scenario case and a run request as the closed loop's plain description
// (nanoservo/closed_loop/loop_input.hpp): the one host mapping, used by `nanoservo sim`
// (run.cpp) and by the processor-in-the-loop host (tests/target/pil_host.cpp), so the loop the
// target proves bit-exact is the loop that writes metrics.json. Everything that needs the host
// is done here: the stage's matrix exponentials and calibration, the supervisor's limits
// scaled to the encoder, seconds rounded to samples, the output disturbance's table, the blob.
#include <cstdint>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/closed_loop/loop_input.hpp"
#include "nanoservo/closed_loop/loop_metrics.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {

struct ScenarioLoop {
  closed_loop::LoopInput input{};
  // Not in the description (its table is filled with sin(); the target runs without one).
  std::vector<double> output_disturbance_m;
  std::int64_t output_disturbance_start = 0;
  // The stage as built, for the run's report (StageInfo).
  std::string stage_preset;
  HysteresisCalibration calibration{};
  stage::StagePhysics physics{};
  bool interference = false;  // the firmware injects the scenario's [interference]

  // The board's plant: the description's, with the output disturbance played from the table
  // above (so the ScenarioLoop must outlive the board).
  [[nodiscard]] PlantSetup plant_setup() const;
};

// Throws ScenarioError for "none | wp | robust" misspelt.
AntiwindupMode parse_mode(const std::string& aw);

// Throws ScenarioError for a request that cannot run: unknown mode or format, a controller
// without that format, or one designed for another sample rate.
void check_request(const Scenario& scenario, const RunRequest& request,
                   const ControllerSet& controllers);

// Throws ScenarioError for a request check_request refuses, an unknown --stage preset, or a
// controller whose blob cannot carry the scenario's actuator bounds.
ScenarioLoop describe_loop(const Scenario& scenario, const CaseSpec& spec,
                           const RunRequest& request, const ControllerSet& controllers);

// The window's indices in the runner's Metrics (L2[e] as its square root, the time of e_m, the
// shares of saturated samples).
void write_window_metrics(const closed_loop::WindowIndices& window, double sample_rate_hz,
                          Metrics& m);

}  // namespace nanoservo::sim
