#pragma once
// The plain description of one closed-loop run: everything the host computes for it (the
// discretized stage and its calibration, the DAC, the encoder with its injected faults, the
// firmware's reference, test signal and supervisor limits, the window of the paper's indices
// (Sec. V-B) and the controller blob), in values and fixed-size storage only. Whatever needs
// libm (matrix exponentials, seconds rounded to samples, limits rounded to counts) is done by
// the host before this (sim/src/runner/scenario_loop.cpp); loop_setup.hpp turns it into the
// board's and the firmware's configuration on host and target alike, and wire_format.hpp
// carries it to a target. Firmware-clean: no heap, no pointers, no exceptions.
#include <cstddef>
#include <cstdint>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/control/signals.hpp"
#include "nanoservo/reference/injection_generator.hpp"
#include "nanoservo/reference/reference_generator.hpp"
#include "nanoservo/sim/simulated_plant.hpp"
#include "nanoservo/supervisor/supervisor.hpp"

namespace nanoservo::closed_loop {

enum class LoopNumeric : std::uint32_t { kF32 = 0, kQ31 = 1 };

struct LoopRun {
  LoopNumeric numeric = LoopNumeric::kF32;
  AntiwindupMode mode = AntiwindupMode::kRobust;
  double sample_rate_hz = static_cast<double>(kControlRateHz);
  std::int64_t total_samples = 0;
  std::int64_t window_first = 0;  // the paper's indices over samples [first, last]
  std::int64_t window_last = 0;
};

// The stage as the host identified, varied and calibrated it (plant_setup.hpp).
struct LoopStage {
  sim::DiscreteStageMatrices matrices{};
  sim::BoucWenParameters hysteresis{};
  sim::StageState initial{};  // at rest at 0 V
};

struct LoopActuator {
  sim::DacParameters dac{};       // sigma1_v, sigma2_v: the scenario's actuator bounds
  bool computation_delay = true;  // the code of tick n drives period n + 1
};

struct LoopSensor {
  // The encoder model, with the homing offset (count 0 at rest with 0 V) and the injected
  // faults as sample indices (a jump, a lost signal).
  sim::EncoderParameters encoder{};
  double um_per_count = 0.0012;  // the firmware's count conversion (ServoConfig::um_per_count)
};

// The firmware's reference (reference::ReferenceConfig), in double until configure.
struct LoopReference {
  reference::Waveform waveform = reference::Waveform::kSine;  // kSine or kTriangle
  double turnaround_fraction = 0.0;                           // kTriangle: rounded turn-arounds
  double amplitude_um = 50.0;
  double offset_um = 50.0;
  double frequency_hz = 50.0;
  double phase_rad = 0.0;
  std::uint32_t ramp_samples = 0;
};

// The scenario's [interference] as the firmware's test-signal injection, added ahead of the
// controller's saturation (ServoConfig::injection); kOff injects nothing.
struct LoopInjection {
  reference::InjectionShape shape = reference::InjectionShape::kOff;
  double amplitude_v = 0.0;
  double frequency_hz = 5.0;
  double width_s = 0.004;
  double start_s = 0.0;  // from the first tracking sample
};

struct LoopInput {
  LoopRun run{};
  LoopStage stage{};
  LoopActuator actuator{};
  LoopSensor sensor{};
  LoopReference reference{};
  LoopInjection injection{};
  supervisor::SupervisorConfig supervisor{};  // limits in counts of this run's encoder
  std::uint32_t blob_size = 0;                // the coefficients as ServoApp loads them
  std::byte blob[blob::kMaxBlobBytes]{};
};

}  // namespace nanoservo::closed_loop
