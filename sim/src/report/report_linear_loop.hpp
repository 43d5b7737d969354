#pragma once
// The linear robustness certificate next to the simulated sweeps (tools/design/README.md, "Loop
// shape and robustness"): is the LINEAR discrete closed loop of Fig. 3 with ũ = 0 stable for a
// perturbed stage? That loop is the shipped controller's realized K and internal model A_d/Λ_d (the
// dequantized f32 or Q31 sections, as the firmware runs them), the one-sample computation delay and
// the ZOH of the perturbed stage (stage_physics.hpp: load and resonance/damping variation), with no
// saturation and no hysteresis. With ũ = 0 the antiwindup paths θ1, θ2 carry nothing, so the
// answer is the same for every antiwindup mode: where this loop is unstable, no antiwindup
// scheme can hold the bounds. The math is the design library's (realize's δ-form sections and
// interconnection, model's ZOH), the same path realize verifies a controller with.
#include <string>

#include "controller_source.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/stage/stage_physics.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {

struct LinearLoopCheck {
  bool stable = false;
  double max_pole_radius = 0.0;  // largest |z| of the closed-loop poles
  double max_real_rad_s = 0.0;   // largest ln|z|·fs (continuous equivalent), z = 0 left out
};

struct LinearLoopSetup {
  std::string numeric = "f32";  // which realized coefficients: f32 | q31
  double sample_rate_hz = static_cast<double>(kControlRateHz);
  int computation_delay_samples = 1;
};

[[nodiscard]] LinearLoopSetup linear_loop_setup(const Scenario& scenario,
                                                const std::string& numeric);

// Throws ScenarioError if the controller has no coefficients in `setup.numeric`.
[[nodiscard]] LinearLoopCheck check_linear_loop(const ControllerSet& controller,
                                                const stage::StagePhysics& true_stage,
                                                const LinearLoopSetup& setup);

// The true stage of a scenario case as the simulator builds it (run.cpp: variation, then load),
// without the hysteresis calibration.
[[nodiscard]] stage::StagePhysics case_physics(const CaseSpec& spec);

// The stable ranges around the nominal stage on fine grids: loads 0, step, 2·step, ... up to
// max (the last load of the unbroken stable chain from 0 g, −1 if 0 g is unstable), and
// resonance scales 1 ± k·step within [min, max] (the stable interval containing 1).
struct LinearStabilityRange {
  double load_step_g = 1.0;
  double load_max_g = 300.0;
  double max_stable_load_g = -1.0;
  double scale_step = 0.005;
  double scale_min = 0.5;
  double scale_max = 1.5;
  double stable_scale_min = 0.0;  // 0 / 0 if the nominal stage is unstable
  double stable_scale_max = 0.0;
};
[[nodiscard]] LinearStabilityRange linear_stability_range(const ControllerSet& controller,
                                                          const LinearLoopSetup& setup,
                                                          LinearStabilityRange grid = {});

}  // namespace nanoservo::sim
