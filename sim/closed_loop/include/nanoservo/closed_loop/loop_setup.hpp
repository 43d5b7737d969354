#pragma once
// From the run's description (loop_input.hpp) to what the board and the firmware are built
// and configured with: the simulated plant, the DAC latching, and the firmware's ServoConfig
// (count conversion, latch timing, antiwindup mode, supervisor limits, reference, test signal).
// The one place where the description becomes a configuration, so `nanoservo sim`, the
// processor-in-the-loop host and the target image run the same loop. Firmware-clean.
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/closed_loop/loop_input.hpp"
#include "nanoservo/sim/sim_board.hpp"

namespace nanoservo::closed_loop {

// `output_disturbance_m` plays a table the caller owns: the description carries none (the
// host fills it with sin(), and the target runs without one).
inline sim::PlantSetup plant_setup(const LoopInput& in,
                                   sim::PeriodicSignal output_disturbance_m = {}) {
  sim::PlantSetup setup;
  setup.matrices = in.stage.matrices;
  setup.hysteresis = in.stage.hysteresis;
  setup.initial = in.stage.initial;
  setup.dac = in.actuator.dac;
  setup.encoder = in.sensor.encoder;
  setup.output_disturbance_m = output_disturbance_m;
  return setup;
}

// The app latches the DAC itself (ServoConfig::latch): the board adds no delay of its own
// (SimBoard's computation_delay stays false). With the computation delay the app latches at
// the tick instant (kNextTick), where the board's own LDAC pulse latches the same code and lets
// the plant step before the firmware step (sim_board.hpp: the same results, and the plant's
// arithmetic overlaps the firmware step).
inline sim::DacLatch dac_latch(const LoopInput& in) {
  return in.actuator.computation_delay ? sim::DacLatch::kAtTick : sim::DacLatch::kByFirmware;
}

inline app::ServoConfig servo_config(const LoopInput& in) {
  app::ServoConfig config;
  config.um_per_count = static_cast<float>(in.sensor.um_per_count);
  config.supervisor = in.supervisor;
  config.zero_count = 0;  // homed: count 0 at rest with 0 V (the encoder's zero_offset_m)
  config.dac_full_scale_v = static_cast<float>(in.actuator.dac.span_v);
  config.latch =
      in.actuator.computation_delay ? app::LatchTiming::kNextTick : app::LatchTiming::kEndOfStep;
  config.mode = in.run.mode;
  config.rest_at_measured_position = true;
  reference::ReferenceConfig& ref = config.reference;
  ref.waveform = in.reference.waveform;
  ref.turnaround_fraction = static_cast<float>(in.reference.turnaround_fraction);
  ref.amplitude_um = static_cast<float>(in.reference.amplitude_um);
  ref.offset_um = static_cast<float>(in.reference.offset_um);
  ref.frequency_hz = static_cast<float>(in.reference.frequency_hz);
  ref.phase_rad = static_cast<float>(in.reference.phase_rad);
  ref.sample_rate_hz = static_cast<float>(in.run.sample_rate_hz);
  ref.ramp_samples = in.reference.ramp_samples;
  reference::InjectionConfig& injection = config.injection;
  injection.shape = in.injection.shape;
  if (injection.shape != reference::InjectionShape::kOff) {
    injection.amplitude_v = static_cast<float>(in.injection.amplitude_v);
    injection.frequency_hz = static_cast<float>(in.injection.frequency_hz);
    injection.width_s = static_cast<float>(in.injection.width_s);
    injection.start_s = static_cast<float>(in.injection.start_s);
  }
  return config;
}

}  // namespace nanoservo::closed_loop
