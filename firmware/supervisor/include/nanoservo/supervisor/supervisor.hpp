#pragma once
// Servo supervisor: the state machine idle → arming → tracking → fault, fault detection with a
// latched reason, and the bounded ramp of the DAC command to a safe code.
//
//   idle     --arm()-->            arming    (coefficients must be loaded)
//   arming   --arming_samples-->   tracking  (all sensor checks passed every sample)
//   arming, tracking --disarm()--> idle      (DAC ramps to safe)
//   any      --fault-->            fault     (first reason latched, DAC ramps to safe)
//   fault    --clear_fault()-->    idle      (only once the DAC has reached the safe code)
//
// Checks, per sample:
//   always (not in fault): deadline overrun (HAL tick overrun count changed)
//   arming and tracking:   encoder signal lost, encoder jump, travel limits
//   tracking, after the controller step: non-finite controller state or command (float),
//                          saturation count since arming above threshold (Q31)
//   any time, between samples: report_bad_blob() (the loader rejected a coefficient blob)
// In fault further faults are added to fault_mask() but the latched reason stays the first.
//
// DAC ramp bound: whenever the supervisor is not tracking, the command moves from the last
// tracking (or current) code toward safe_dac_code by a fixed step ⌈|Δ| / fault_ramp_samples⌉
// per sample, starting in the sample in which the fault was detected. It reaches the safe code
// after at most fault_ramp_samples samples (including that first one) and never overshoots;
// the slew is at most ⌈2^bits / fault_ramp_samples⌉ codes per sample. One 32-bit division at
// the start of a ramp, none per sample.
//
// Integer arithmetic only, no format dependence: the servo app converts positions to encoder
// counts and the controller output to a DAC code before it reaches the supervisor.
#include <cstdint>

#include "nanoservo/supervisor/fault_codes.hpp"

namespace nanoservo::supervisor {

enum class State : std::uint8_t { kIdle = 0, kArming = 1, kTracking = 2, kFault = 3 };

constexpr const char* to_string(State state) {
  switch (state) {
    case State::kIdle:
      return "idle";
    case State::kArming:
      return "arming";
    case State::kTracking:
      return "tracking";
    case State::kFault:
      return "fault";
  }
  return "unknown";
}

struct SupervisorConfig {
  // The encoder count the default limits below are written for (the paper's 1.2 nm encoder).
  static constexpr double kDefaultCountNm = 1.2;
  std::uint32_t max_encoder_step_counts = 2000;  // 2.4 µm per sample at 1.2 nm: 48 mm/s
  std::int32_t travel_min_counts = -4167;        // −5 µm at 1.2 nm/count
  std::int32_t travel_max_counts = 100000;       // 120 µm
  std::uint32_t saturation_threshold = 0;        // Q31: saturations allowed since arming
  std::uint32_t arming_samples = 200;            // 10 ms at 20 kHz of clean sensor data
  std::uint32_t fault_ramp_samples = 200;        // DAC reaches safe within this many samples
  std::uint32_t safe_dac_code = 0;               // 0 V on the AD5791 over 0–10 V
  std::uint32_t dac_max_code = (1U << 20) - 1U;
};

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] ConfigStatus : std::uint8_t;
enum class ConfigStatus : std::uint8_t {
  kOk = 0,
  kNotIdle,      // configure only in idle
  kBadRamp,      // fault_ramp_samples must be >= 1
  kBadTravel,    // travel_min_counts must be < travel_max_counts
  kBadSafeCode,  // safe_dac_code > dac_max_code
};

// Sensor and timing data of one sample, in integer units.
struct SensorObservation {
  std::int32_t encoder_count = 0;    // raw free-running count (wraps at 2^32)
  std::int32_t position_counts = 0;  // count relative to the zero position (wrap-safe)
  bool encoder_signal_ok = true;
  std::uint32_t overrun_count = 0;  // HAL tick's cumulative overrun count
};

struct ControllerHealth {
  bool nonfinite = false;              // float: sticky flag or non-finite DAC command
  std::uint32_t saturation_count = 0;  // Q31: since the last controller reset (arming)
};

struct [[nodiscard]] TickPlan {
  bool run_controller = false;    // state is tracking after the sensor checks
  bool entered_tracking = false;  // first tracking sample: reset controller, start reference
};

class Supervisor {
 public:
  ConfigStatus configure(const SupervisorConfig& config) {
    if (state_ != State::kIdle) return ConfigStatus::kNotIdle;
    if (config.fault_ramp_samples == 0) return ConfigStatus::kBadRamp;
    if (!(config.travel_min_counts < config.travel_max_counts)) return ConfigStatus::kBadTravel;
    if (config.safe_dac_code > config.dac_max_code) return ConfigStatus::kBadSafeCode;
    config_ = config;
    command_ = config.safe_dac_code;
    ramp_step_ = 0;
    return ConfigStatus::kOk;
  }

  // Between samples. Requires loaded coefficients; false if not idle or nothing to run.
  bool arm(bool coefficients_ready) {
    if (state_ != State::kIdle || !coefficients_ready) return false;
    state_ = State::kArming;
    arming_progress_ = 0;
    return true;
  }

  // Between samples: arming or tracking → idle, the DAC ramps to safe.
  void disarm() {
    if (state_ != State::kArming && state_ != State::kTracking) return;
    state_ = State::kIdle;
    start_ramp();
  }

  // Between samples: the coefficient loader rejected a blob.
  void report_bad_blob() { raise(FaultCode::kBadCoefficientBlob); }

  // Between samples. Fault → idle once the ramp has reached the safe code.
  bool clear_fault() {
    if (state_ != State::kFault || command_ != config_.safe_dac_code) return false;
    state_ = State::kIdle;
    latched_ = FaultCode::kNone;
    fault_mask_ = 0;
    return true;
  }

  // Per sample, first: sensor and timing checks; says whether the controller runs. Inlined
  // into the ISR (its one caller), where a call costs a third of the checks.
  [[gnu::always_inline]] TickPlan begin_sample(const SensorObservation& s) {
    TickPlan plan;
    if (!have_baseline_) {  // first sample since boot: nothing to compare against yet
      last_overrun_count_ = s.overrun_count;
      last_count_ = s.encoder_count;
      have_baseline_ = true;
    }
    const bool overrun = s.overrun_count != last_overrun_count_;
    last_overrun_count_ = s.overrun_count;
    const bool check_sensors = state_ == State::kArming || state_ == State::kTracking;
    // Wrap-safe difference of the free-running count (two's complement, C++20 conversion).
    const auto step = static_cast<std::int32_t>(static_cast<std::uint32_t>(s.encoder_count) -
                                                static_cast<std::uint32_t>(last_count_));
    const std::uint32_t step_magnitude =
        step < 0 ? 0U - static_cast<std::uint32_t>(step) : static_cast<std::uint32_t>(step);
    last_count_ = s.encoder_count;
    if (overrun) raise(FaultCode::kDeadlineOverrun);
    if (check_sensors) {
      if (!s.encoder_signal_ok) raise(FaultCode::kEncoderSignalLost);
      if (step_magnitude > config_.max_encoder_step_counts) raise(FaultCode::kEncoderJump);
      if (s.position_counts < config_.travel_min_counts ||
          s.position_counts > config_.travel_max_counts) {
        raise(FaultCode::kTravelLimit);
      }
    }
    if (state_ == State::kArming) {
      ++arming_progress_;
      if (arming_progress_ >= config_.arming_samples) {
        state_ = State::kTracking;
        plan.entered_tracking = true;
      }
    }
    plan.run_controller = state_ == State::kTracking;
    return plan;
  }

  // Per sample, after the controller step (only if it ran).
  void check_controller(const ControllerHealth& h) {
    if (state_ != State::kTracking) return;
    if (h.nonfinite) raise(FaultCode::kNonFinite);
    if (h.saturation_count > config_.saturation_threshold) {
      raise(FaultCode::kAccumulatorSaturation);
    }
  }

  // Per sample, last: the DAC code to write. `controller_code` is used only while tracking.
  std::uint32_t dac_code(std::uint32_t controller_code) {
    if (state_ == State::kTracking) {
      command_ = controller_code > config_.dac_max_code ? config_.dac_max_code : controller_code;
      return command_;
    }
    const std::uint32_t safe = config_.safe_dac_code;
    if (command_ < safe) {
      command_ = safe - command_ > ramp_step_ ? command_ + ramp_step_ : safe;
    } else if (command_ > safe) {
      command_ = command_ - safe > ramp_step_ ? command_ - ramp_step_ : safe;
    }
    return command_;
  }

  State state() const { return state_; }
  FaultCode latched_fault() const { return latched_; }
  std::uint16_t fault_mask() const { return fault_mask_; }
  std::uint32_t fault_count() const { return fault_count_; }  // faults raised since boot
  std::uint32_t command() const { return command_; }
  const SupervisorConfig& config() const { return config_; }

 private:
  void raise(FaultCode code) {
    fault_mask_ = static_cast<std::uint16_t>(fault_mask_ | fault_bit(code));
    ++fault_count_;
    if (state_ == State::kFault) return;
    latched_ = code;
    state_ = State::kFault;
    start_ramp();
  }

  void start_ramp() {
    const std::uint32_t safe = config_.safe_dac_code;
    const std::uint32_t distance = command_ > safe ? command_ - safe : safe - command_;
    const std::uint32_t n = config_.fault_ramp_samples;
    ramp_step_ = distance / n + (distance % n != 0U ? 1U : 0U);
  }

  SupervisorConfig config_{};
  State state_ = State::kIdle;
  FaultCode latched_ = FaultCode::kNone;
  std::uint16_t fault_mask_ = 0;
  std::uint32_t fault_count_ = 0;
  std::uint32_t arming_progress_ = 0;
  std::uint32_t last_overrun_count_ = 0;
  std::int32_t last_count_ = 0;
  std::uint32_t command_ = 0;
  std::uint32_t ramp_step_ = 0;
  bool have_baseline_ = false;
};

}  // namespace nanoservo::supervisor
