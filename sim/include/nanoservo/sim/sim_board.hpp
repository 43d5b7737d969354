#pragma once
// SimBoard: the host HAL backend (app/board.hpp) that puts the simulated stage behind the
// firmware, in lockstep with simulated time (SITL style, as in PX4/ArduPilot). The firmware
// code above it is the same that runs on the MCU; only the peripherals are simulated.
//
// One control period n, driven by the lockstep runner (lockstep.hpp):
//   begin_tick():  the encoder reading at t = nT (the firmware reads it in its step), taken
//                  when the plant reached nT,
//   firmware step: reads encoder(), writes dac() and latches it (LDAC),
//   end_tick():    the plant advances over [nT, (n+1)T) with the DAC output held (ZOH)
//                  (with kAtTick below, begin_tick() did that already).
// With the computation delay on (the default, as on a real ISR whose step ends after the
// sampling instant), the code latched during tick n reaches the amplifier at the next LDAC,
// t = (n+1)T; the plant's period n is driven by the code latched during tick n-1.
// Without it the code acts at once (an infinitely fast controller).
//
// LDAC at the tick (DacLatch::kAtTick): the board pulses LDAC itself at t = nT, as a timer
// output wired to the AD5791's LDAC pin would. That is the instant ServoApp's
// LatchTiming::kNextTick latches at (first thing in its step, before the code changes), so the
// firmware's own latch then latches the same code again and changes nothing. The code that
// drives period n is then known at begin_tick(), and begin_tick() steps the plant over
// [nT, (n+1)T) right away and takes the reading for (n+1)T; end_tick() only ends the tick.
// Same operations on the same values, the noise drawn in the same order, so the same results
// as stepping at end_tick(); what changes is the program order. The plant's period n depends
// on the code of tick n-1 only, and stepped before the firmware step of tick n (instead of
// after it) its arithmetic overlaps the controller's dependency chain of tick n in the
// processor (sim/README.md, "Throughput"). Only for firmware that latches at the
// start of its step: with kEndOfStep the plant would get each code one period late.
// kByFirmware (the default) steps at end_tick() with whatever the step latched, for any latch
// timing.
//
// Float environment: while the board exists, the thread that constructed it runs with the
// target's float semantics (hal/float_environment.hpp): flush-to-zero by default, as the MCU
// start-up code sets it on the FPU cores, so the θ states never turn subnormal on the host either
// (numeric/README.md) and the step's time does not depend on the data. Construct the board on the
// thread that steps it. A board for a soft-float core's run (Cortex-M3, the processor-in-the-loop
// host) passes kGradual. The previous mode comes back when the board is destroyed; boards on one
// thread nest. On the MCU (processor-in-the-loop image) the board leaves the environment to the
// start-up code.
//
// Header-only, heap-free, libm-free (the MCU build of the processor-in-the-loop runs the same
// plant behind its own real peripherals).
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/app/board.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "nanoservo/hal/stm32g4/clock.hpp"
#include "nanoservo/sim/simulated_plant.hpp"

namespace nanoservo::sim {

class SimDac {
 public:
  static constexpr unsigned kBits = 20;
  void write(std::uint32_t code) { pending_ = code; }
  void latch() {
    latched_ = pending_;
    ++latch_count_;
  }
  [[nodiscard]] std::uint32_t latched() const { return latched_; }
  [[nodiscard]] std::uint32_t latch_count() const { return latch_count_; }

 private:
  std::uint32_t pending_ = 0;
  std::uint32_t latched_ = 0;
  std::uint32_t latch_count_ = 0;
};

class SimEncoder {
 public:
  [[nodiscard]] app::EncoderSample read() const { return sample_; }
  // Field by field: a whole-struct copy makes GCC pack the returned sample into one 64-bit
  // register (shifts and ors) before the store, every sample.
  void set(const app::EncoderSample& s) {
    sample_.count = s.count;
    sample_.signal_ok = s.signal_ok;
    sample_.index_seen = s.index_seen;
  }

 private:
  app::EncoderSample sample_{};
};

// Lockstep ticks never overrun: the simulated time waits for the step. Overruns can be
// injected to exercise the supervisor.
class SimTick {
 public:
  [[nodiscard]] std::uint32_t overrun_count() const { return overruns_; }
  void begin_step() { in_step_ = true; }
  void end_step() { in_step_ = false; }
  void inject_overrun() { ++overruns_; }
  [[nodiscard]] bool in_step() const { return in_step_; }

 private:
  std::uint32_t overruns_ = 0;
  bool in_step_ = false;
};

// Simulated core clock (170 MHz, NUCLEO-G474RE) advancing with simulated time.
class SimCycles {
 public:
  static constexpr std::uint32_t kCyclesPerSample = hal::stm32g4::kSysclkHz / kControlRateHz;
  [[nodiscard]] std::uint32_t now() const { return now_; }
  void advance_sample() { now_ += kCyclesPerSample; }

 private:
  std::uint32_t now_ = 0;
};

// Telemetry bytes go to a caller-provided buffer (or are only counted when it is empty).
class SimTelemetry {
 public:
  SimTelemetry() = default;
  explicit SimTelemetry(std::span<std::byte> buffer) : buffer_(buffer) {}
  std::size_t write(std::span<const std::byte> bytes) {
    std::size_t accepted = 0;
    for (const std::byte b : bytes) {
      if (used_ < buffer_.size()) buffer_[used_++] = b;
      ++accepted;
    }
    total_ += accepted;
    return accepted;
  }
  [[nodiscard]] std::size_t total_bytes() const { return total_; }
  [[nodiscard]] std::span<const std::byte> captured() const { return buffer_.first(used_); }

 private:
  std::span<std::byte> buffer_{};
  std::size_t used_ = 0;
  std::size_t total_ = 0;
};

class SimPin {
 public:
  void set(bool level) { level_ = level; }
  void toggle() { level_ = !level_; }
  [[nodiscard]] bool level() const { return level_; }

 private:
  bool level_ = false;
};

// Who latches the DAC (header comment).
enum class DacLatch : std::uint8_t {
  kByFirmware = 0,  // only the firmware's latch(); the plant steps at end_tick()
  kAtTick = 1,      // the board latches at begin_tick() and steps the plant there
};

class SimBoard {
 public:
  SimBoard(const PlantSetup& plant, bool computation_delay,
           hal::Underflow underflow = hal::kFirmwareUnderflow,
           DacLatch dac_latch = DacLatch::kByFirmware)
      : float_environment_(underflow),
        plant_(plant),
        next_reading_(plant_.read_encoder()),
        computation_delay_(computation_delay),
        latch_at_tick_(dac_latch == DacLatch::kAtTick) {}

  SimDac& dac() { return dac_; }
  SimEncoder& encoder() { return encoder_; }
  SimTick& tick() { return tick_; }
  SimCycles& cycles() { return cycles_; }
  SimTelemetry& telemetry() { return telemetry_; }
  SimPin& timing_pin() { return timing_pin_; }
  SimPin& fault_led() { return fault_led_; }

  // The tick instant t = nT, before the firmware step of tick n: the sensor reading at nT;
  // with kAtTick also the LDAC pulse and the plant's period n.
  void begin_tick() {
    encoder_.set(next_reading_);
    if (latch_at_tick_) {
      dac_.latch();
      step_period();
    }
  }

  // After the firmware step of tick n: with kByFirmware the plant's period n, driven by what
  // the step latched.
  void end_tick() {
    if (!latch_at_tick_) step_period();
    previous_latched_ = dac_.latched();
    cycles_.advance_sample();
  }

  void set_telemetry_buffer(std::span<std::byte> buffer) { telemetry_ = SimTelemetry(buffer); }

  [[nodiscard]] const SimulatedPlant& plant() const { return plant_; }
  [[nodiscard]] std::uint32_t applied_code() const { return applied_code_; }
  [[nodiscard]] bool computation_delay() const { return computation_delay_; }

 private:
  // Advances the plant over [nT, (n+1)T) and samples the sensor at (n+1)T: the reading
  // depends only on the plant, so taking it now or at the next begin_tick() is the same.
  // The reading is stored field by field, as in SimEncoder::set (a whole-struct copy makes
  // GCC pack it into one register first).
  void step_period() {
    const std::uint32_t code = computation_delay_ ? previous_latched_ : dac_.latched();
    applied_code_ = code;
    plant_.advance(code);
    const app::EncoderSample reading = plant_.read_encoder();
    next_reading_.count = reading.count;
    next_reading_.signal_ok = reading.signal_ok;
    next_reading_.index_seen = reading.index_seen;
  }

  hal::BoardFloatEnvironment float_environment_;  // first: set before and kept after the rest
  SimulatedPlant plant_;
  app::EncoderSample next_reading_{};  // taken when the plant reached the coming tick
  SimDac dac_{};
  SimEncoder encoder_{};
  SimTick tick_{};
  SimCycles cycles_{};
  SimTelemetry telemetry_{};
  SimPin timing_pin_{};
  SimPin fault_led_{};
  bool computation_delay_ = true;
  bool latch_at_tick_ = false;
  std::uint32_t previous_latched_ = 0;
  std::uint32_t applied_code_ = 0;
};

static_assert(app::ServoBoard<SimBoard>);

}  // namespace nanoservo::sim
