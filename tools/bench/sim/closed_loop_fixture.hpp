#pragma once
// The closed loop the throughput benchmark and the profiling driver measure: the paper stage
// of (31) (Bouc-Wen on, the one-sample form (FS-1) with 4 RK4 sub-steps on its sub-step path,
// DAC, encoder with noise) behind SimBoard, and ServoApp with the
// generated paper_50hz design tracking 50 +- 50 um at 50 Hz (or the firmware kernels'
// representative 12-section controller when this build has no generated design).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <numbers>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/sim/sim_board.hpp"
#include "nanoservo/testing/representative_design.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::bench {

inline ControllerSet bench_controller() {
  if (const char* dir = std::getenv("NANOSERVO_BENCH_CONTROLLER")) return load_controller_dir(dir);
  try {
    return builtin_controller("paper_50hz");
  } catch (const ScenarioError&) {
  }
  ControllerSet set;
  set.origin = "representative 12-section robust-AW controller";
  set.coefficients.f32 = testing::representative_f32(0.0F, 10.0F);
  set.coefficients.q31 = testing::representative_q31(0.0F, 10.0F);
  set.coefficients.has_f32 = set.coefficients.has_q31 = true;
  return set;
}

inline PlantSetup paper_stage() {
  return homed_identified_stage(hysteresis_preset("paper"), 5e-5, 4);
}

// One period (400 samples at 20 kHz) of the open-loop drive 3.41 (1 - cos(2 pi 50 t)) V as
// 20-bit DAC codes over 0-10 V: the full-stroke 50 Hz motion of the tracking scenarios.
inline std::vector<std::uint32_t> full_stroke_50hz_codes() {
  std::vector<std::uint32_t> codes(400);
  for (std::size_t i = 0; i < codes.size(); ++i) {
    const double v =
        3.41 * (1.0 - std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / 400.0));
    codes[i] = static_cast<std::uint32_t>(std::lround(v / 10.0 * 1048575.0));
  }
  return codes;
}

// ServoApp on a SimBoard, armed and tracking. App is a ServoApp<SimBoard, Format, Controller>.
// The app's default LatchTiming::kNextTick, with the board's LDAC at the tick (sim_board.hpp)
// unless kLatch says otherwise (kByFirmware: the plant steps after the firmware step).
template <class App, DacLatch kLatch = DacLatch::kAtTick>
struct ClosedLoop {
  SimBoard board{paper_stage(), false, hal::kFirmwareUnderflow, kLatch};
  std::unique_ptr<App> servo = std::make_unique<App>(board);

  // False when the app refused the controller or the configuration.
  bool start(const ControllerSet& set, AntiwindupMode mode) {
    std::vector<std::byte> bytes(blob::kMaxBlobBytes);
    const blob::BlobContents contents{&set.coefficients.f32, &set.coefficients.q31};
    bytes.resize(blob::serialize_coefficient_blob(contents, bytes).size);
    app::ServoConfig config;
    config.mode = mode;
    config.reference.amplitude_um = 50.0F;
    config.reference.offset_um = 50.0F;
    config.reference.frequency_hz = 50.0F;
    config.reference.phase_rad = 1.5707964F;
    return servo->load_coefficients(bytes) == app::AppStatus::kOk &&
           servo->configure(config) == app::AppStatus::kOk && servo->arm();
  }

  // One simulated sample: sensor, firmware step, plant period.
  [[gnu::always_inline]] inline void step() {
    board.begin_tick();
    servo->on_tick();
    board.end_tick();
  }

  bool tracking() const { return servo->supervisor().state() == supervisor::State::kTracking; }
};

}  // namespace nanoservo::sim::bench
