#pragma once
// Host-side set-up of the simulated plant: the matrix exponentials (Eigen), the hysteresis
// presets and their calibration. Never compiled for the MCU; its results are plain numbers
// that the stepping core (simulated_plant.hpp) takes.
#include <string>

#include "nanoservo/sim/bouc_wen.hpp"
#include "nanoservo/sim/discrete_stage.hpp"
#include "nanoservo/sim/simulated_plant.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::sim {

inline constexpr double kStrokeM = 100.0e-6;  // 0-100 um (Sec. III-A)

// ZOH of the cascade over sample_time / sub_steps: Phi = e^{A Ts}, gamma = int_0^Ts e^{A t} dt B,
// from one exponential of the augmented matrix [[A, B], [0, 0]] Ts. Structural zeros (the
// electrical pole does not see the mechanics) are kept exactly zero.
DiscreteStageMatrices discretize(const stage::StagePhysics& physics, double sample_time_s,
                                 int sub_steps);

// Stage presets (tools/design/README.md, "Bouc-Wen placement"): `paper` (loop width 6 % of the
// output range for a quasi-static full-stroke drive), `stress` (12 %), and `linear` (hysteresis
// off).
BoucWenParameters hysteresis_preset(const std::string& name);  // throws std::invalid_argument

// The identification in Sec. III-B measured the real stage, hysteresis included, so the
// identified G describes the stage's full-stroke quasi-static behaviour. With H(q) switched on,
// the linear part behind it must then have a static gain larger by gain_compensation, so that a
// quasi-static drive from 0 V to stroke / G(0) sweeps the whole stroke, and the encoder is
// homed (count 0) at the position the stage rests at with 0 V applied on the periodic loop.
// Without hysteresis: compensation 1, offset 0, h0 = 0.
struct HysteresisCalibration {
  double gain_compensation = 1.0;
  double h_at_zero_v = 0.0;          // h on the descending branch at 0 V (steady loop)
  double vp_at_zero_v = 0.0;         // the piezo voltage there, -h by (31) at rest
  double zero_offset_m = 0.0;        // physical rest position at 0 V, read as encoder count 0
  double full_stroke_drive_v = 0.0;  // stroke / G(0)
};

HysteresisCalibration calibrate_hysteresis(const BoucWenParameters& hysteresis,
                                           const stage::StagePhysics& physics,
                                           double stroke_m = kStrokeM);

// The stage at rest at 0 V on the periodic loop: v_p = -h, x_o = zero_offset_m, still.
StageState rest_state(const HysteresisCalibration& c);

// The stage physics with the calibration applied (force constant scaled).
stage::StagePhysics calibrated_physics(const stage::StagePhysics& physics,
                                       const HysteresisCalibration& c);

// The stage options of a scenario case or a virtual board (`--load-g`, `--resonance-scale`,
// `--damping-scale`): a load on the platform, and the resonance and damping-ratio factors of
// stage::with_variation.
struct StageVariation {
  double load_g = 0.0;
  double resonance_scale = 1.0;
  double damping_scale = 1.0;
};

// The physics of the simulated stage's linear part: the identified stage varied, then loaded,
// then calibrated (the calibration belongs to the stage as identified). The one mapping the
// scenario runner and the virtual board build their stage from.
stage::StagePhysics varied_physics(const StageVariation& variation,
                                   const HysteresisCalibration& calibration);

// The true b0/(s³ + a2 s² + a1 s + a0) of that linear part for a stage preset (`linear`,
// `paper`, `stress`; the hysteretic presets' gain compensation included): what an
// identification on the simulated stage is measured against (tests identify.*). Throws
// std::invalid_argument for an unknown preset.
stage::StageCoefficients simulated_stage_coefficients(const std::string& preset,
                                                      const StageVariation& variation);

// The identified stage with `hysteresis`, calibrated and homed (at rest at 0 V on the periodic
// loop, reading count 0), discretized at sample_time_s with sub_steps: the set-up every
// scenario starts from before its variations, actuator and sensor settings.
PlantSetup homed_identified_stage(const BoucWenParameters& hysteresis, double sample_time_s,
                                  int sub_steps);

}  // namespace nanoservo::sim
