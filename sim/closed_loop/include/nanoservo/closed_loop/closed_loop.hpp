#pragma once
// The closed loop: the firmware's ServoApp on a SimBoard, stepped in lockstep with simulated
// time as in sim_board.hpp, with the paper's indices over the window (loop_metrics.hpp). The
// same code runs `nanoservo sim`, the processor-in-the-loop host and the MPS2 PIL image; what
// each adds per sample (the runner's trace and divergence checks, the PIL's hashes and
// telemetry) is its observer. Firmware-clean: no heap, no exceptions, no libm.
#include <cstdint>
#include <span>

#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/closed_loop/loop_input.hpp"
#include "nanoservo/closed_loop/loop_metrics.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/sim/sim_board.hpp"

namespace nanoservo::closed_loop {

// The app for any controller shape; `nanoservo sim` may step an app built for one fixed layout
// instead (sim/src/runner/fixed_layout_app.hpp), with the same results.
template <NumericFormat Format>
using LoopApp = app::ServoApp<sim::SimBoard, Format>;

// Which start-up step refused, and the app's status there.
enum class StartStep : std::uint32_t {
  kStarted = 0,
  kLoadCoefficients = 1,
  kConfigure = 2,
  kArm = 3,
};

struct StartResult {
  StartStep step = StartStep::kStarted;
  app::AppStatus status = app::AppStatus::kOk;
};

// Loads the description's blob, configures the app (loop_setup.hpp) and arms it.
template <class App>
StartResult start_loop(const LoopInput& in, App& servo) {
  app::AppStatus status =
      servo.load_coefficients(std::span<const std::byte>(in.blob, in.blob_size));
  if (status != app::AppStatus::kOk) return {StartStep::kLoadCoefficients, status};
  status = servo.configure(servo_config(in));
  if (status != app::AppStatus::kOk) return {StartStep::kConfigure, status};
  if (!servo.arm()) return {StartStep::kArm, app::AppStatus::kOk};
  return {};
}

// One sample as the loop saw it, in um and V.
struct LoopSample {
  std::int64_t n = 0;
  double y_true_um = 0.0;  // true position in the encoder's frame at nT, before the step
  double r_um = 0.0;       // the controller's r, measured y and command u of step n
  double y_um = 0.0;
  double u_v = 0.0;
  double e_um = 0.0;  // r - y_true
};

struct LoopOutcome {
  std::int64_t samples = 0;  // stepped (fewer than the run's when the observer ended it)
  WindowIndices window{};
};

// Steps a started app (start_loop) and its board over the run. `observe(const LoopSample&)`
// runs after each sample has been counted into the indices; false ends the run there. The
// indices accumulate in a local, so they can stay in registers across on_tick.
template <NumericFormat Format, class App, class Observer>
LoopOutcome step_loop(const LoopInput& in, sim::SimBoard& board, App& servo, Observer&& observe) {
  const PhysicalScale scale = physical_scale<Format>(servo.active_coefficients().scaling);
  const double zero_offset_m = in.sensor.encoder.zero_offset_m;
  WindowAccumulator window(in.run.window_first, in.run.window_last, in.actuator.dac.sigma1_v,
                           in.actuator.dac.sigma2_v);
  std::int64_t n = 0;
  for (; n < in.run.total_samples; ++n) {
    LoopSample s;
    s.n = n;
    s.y_true_um = (board.plant().position_m() - zero_offset_m) * 1e6;
    board.begin_tick();
    servo.on_tick();
    board.end_tick();
    // r, y and u straight from the controller: signals() assembles all ten fields (a copy
    // through the stack every sample), which only some observers need.
    const auto& controller = servo.controller();
    s.r_um = physical_value<Format>(controller.reference(), scale.position);
    s.y_um = physical_value<Format>(controller.measured_position(), scale.position);
    s.u_v = physical_value<Format>(controller.command(), scale.voltage);
    s.e_um = s.r_um - s.y_true_um;
    window.add(n, s.r_um, s.y_um, s.e_um, s.u_v);
    if (!observe(static_cast<const LoopSample&>(s))) {
      ++n;
      break;
    }
  }
  return {n, window.indices()};
}

}  // namespace nanoservo::closed_loop
