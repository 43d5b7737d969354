#pragma once
// IdentifyRun<App>: the main-loop half of the identify mode (firmware/identify/README.md). It
// walks the plan segment by segment: ramps the bias up (open loop), starts each segment on the
// app's excitation, harvests the lock-in's blocks as they complete, turns each finished segment
// into a PointResult and keeps it for the host, then ramps the bias back down and disarms.
// It calls only the app's between-sample entry points (excitation start/ramp, disarm) and
// reads its state; a supervisor that leaves tracking (a fault, the watchdog, a stop) ends the
// run where it is, with the supervisor's own ramp to the safe code.
#include <array>
#include <cmath>
#include <cstdint>

#include "nanoservo/identify/identify_plan.hpp"
#include "nanoservo/identify/point_result.hpp"

namespace nanoservo::identify {

enum class RunState : std::uint8_t {
  kIdle = 0,       // no run since boot
  kArming = 1,     // armed, waiting for the supervisor to track
  kRampUp = 2,     // the bias ramps from the safe code (open loop)
  kMeasuring = 3,  // segments
  kRampDown = 4,   // back to the safe code (open loop)
  kDone = 5,       // every point measured, disarmed
  kAborted = 6,    // the supervisor left tracking, or the main loop lost a block
};

enum class AbortCause : std::uint8_t { kNone = 0, kSupervisor = 1, kLostBlock = 2 };

struct RunScales {
  double sample_rate_hz = 0.0;
  double volts_per_code = 0.0;
  double um_per_count = 0.0;
  std::uint32_t bias_code = 0;  // open loop
  std::uint32_t safe_code = 0;
  std::int32_t amplitude_codes_q8[2]{};
  float amplitude_per_unit_v[2]{};  // closed loop, F32
  std::int32_t amplitude_q31[2]{};  // closed loop, Q31
};

// The scales of a run: the plan's voltages in DAC codes (open loop) and in the controller's
// test-signal units (closed loop: F32 volts, Q31 fractions of the voltage full scale).
struct BoardScales {
  double sample_rate_hz = 0.0;
  double dac_full_scale_v = 0.0;
  std::uint32_t dac_max_code = 0;
  double um_per_count = 0.0;
  std::uint32_t safe_code = 0;
  double voltage_full_scale_v = 1.0;  // Q31 controllers
};

inline RunScales run_scales(const PlanHeader& h, const BoardScales& b) {
  RunScales s;
  s.sample_rate_hz = b.sample_rate_hz;
  s.volts_per_code = b.dac_full_scale_v / b.dac_max_code;
  s.um_per_count = b.um_per_count;
  s.safe_code = b.safe_code;
  s.bias_code = static_cast<std::uint32_t>(
      std::floor(static_cast<double>(h.bias_v) / s.volts_per_code + 0.5));
  const double amplitudes[2] = {static_cast<double>(h.amplitude_v),
                                static_cast<double>(h.amplitude2_v)};
  for (std::size_t i = 0; i < 2; ++i) {
    const double a = amplitudes[i];
    s.amplitude_codes_q8[i] =
        static_cast<std::int32_t>(std::floor(a / s.volts_per_code * 256.0 + 0.5));
    s.amplitude_per_unit_v[i] = static_cast<float>(a * 0x1p-31);
    s.amplitude_q31[i] =
        static_cast<std::int32_t>(std::floor(a / b.voltage_full_scale_v * 2147483648.0 + 0.5));
  }
  return s;
}

template <class App>
class IdentifyRun {
 public:
  static constexpr std::size_t kMaxResults = 2 * kMaxPoints;

  // Between samples, right after the app armed for identification.
  void start(const Plan& plan, const RunScales& scales) {
    plan_storage_ = plan;
    plan_ = &plan_storage_;
    scales_ = scales;
    state_ = RunState::kArming;
    cause_ = AbortCause::kNone;
    results_ = 0;
    segment_ = 0;
    ramp_samples_ = static_cast<std::uint32_t>(
        std::ceil(static_cast<double>(plan.header.ramp_s) * scales.sample_rate_hz));
  }

  // Main loop, every pass.
  void service(App& app) {
    if (!active()) return;
    if (!app.identifying()) {  // fault, disarm, watchdog or stop: the supervisor ramps
      abort(AbortCause::kSupervisor);
      return;
    }
    auto& x = app.excitation();
    if (state_ == RunState::kArming) {
      if (!app.tracking()) return;
      state_ = RunState::kRampUp;
      if (open_loop()) x.ramp_to(scales_.bias_code, ramp_samples_);
      return;
    }
    if (!x.idle() && state_ != RunState::kMeasuring) return;
    if (state_ == RunState::kRampUp) {
      state_ = RunState::kMeasuring;
      start_segment(x);
    } else if (state_ == RunState::kMeasuring) {
      measure(app, x);
    } else if (state_ == RunState::kRampDown) {
      app.disarm();
      state_ = RunState::kDone;
    }
  }

  RunState state() const { return state_; }
  AbortCause cause() const { return cause_; }
  bool active() const {
    return state_ == RunState::kArming || state_ == RunState::kRampUp ||
           state_ == RunState::kMeasuring || state_ == RunState::kRampDown;
  }
  std::uint32_t results() const { return results_; }
  const PointResult& result(std::uint32_t i) const { return stored_[i]; }
  // The point the run was at (the plan index of the current segment).
  std::uint16_t point_reached() const {
    return static_cast<std::uint16_t>(segment_ / amplitudes());
  }
  std::uint32_t segments() const {
    return plan_ == nullptr ? 0U : plan_->header.points * amplitudes();
  }

 private:
  bool open_loop() const { return plan_->header.closed_loop == 0; }
  std::uint32_t amplitudes() const {
    return plan_ != nullptr && plan_->header.amplitude2_v > 0.0F ? 2U : 1U;
  }

  template <class Excitation>
  void start_segment(Excitation& x) {
    const std::uint32_t a = segment_ % amplitudes();
    const PointTiming t = point_timing(plan_->header, plan_->frequency_hz[segment_ / amplitudes()],
                                       scales_.sample_rate_hz);
    Segment s;
    s.increment = t.increment;
    s.amplitude_codes_q8 = scales_.amplitude_codes_q8[a];
    s.amplitude_per_unit_v = scales_.amplitude_per_unit_v[a];
    s.amplitude_q31 = scales_.amplitude_q31[a];
    s.settle_samples = t.settle_samples;
    s.block_samples = t.block_samples;
    s.blocks = plan_->header.blocks;
    accumulator_.begin(scales_.volts_per_code, scales_.um_per_count, t.periods_per_block,
                       t.block_samples);
    harvested_ = 0;
    x.start(s);
  }

  template <class Excitation>
  void measure(App& app, Excitation& x) {
    if (x.handing_over()) return;
    const LockIn& lock_in = x.lock_in();
    while (harvested_ < lock_in.blocks_completed() && harvested_ < plan_->header.blocks) {
      BlockSums sums{};
      if (!lock_in.copy_block(harvested_, sums)) {
        abort(AbortCause::kLostBlock);
        app.disarm();
        return;
      }
      accumulator_.add(sums);
      ++harvested_;
    }
    if (!x.idle() || harvested_ < plan_->header.blocks) return;
    finish_segment();
    if (segment_ < segments()) {
      start_segment(x);
    } else if (open_loop()) {
      state_ = RunState::kRampDown;
      x.ramp_to(scales_.safe_code, ramp_samples_);
    } else {
      app.disarm();
      state_ = RunState::kDone;
    }
  }

  void finish_segment() {
    PointResult r = accumulator_.finish(scales_.sample_rate_hz);
    r.point = point_reached();
    r.amplitude = static_cast<std::uint8_t>(segment_ % amplitudes());
    r.amplitude_v = r.amplitude == 0 ? plan_->header.amplitude_v : plan_->header.amplitude2_v;
    stored_[results_++] = r;
    ++segment_;
  }

  void abort(AbortCause cause) {
    state_ = RunState::kAborted;
    cause_ = cause;
  }

  Plan plan_storage_{};  // a copy: the host may load the next plan while this one runs
  const Plan* plan_ = nullptr;
  RunScales scales_{};
  RunState state_ = RunState::kIdle;
  AbortCause cause_ = AbortCause::kNone;
  std::uint32_t segment_ = 0;
  std::uint32_t harvested_ = 0;
  std::uint32_t ramp_samples_ = 1;
  PointAccumulator accumulator_{};
  std::array<PointResult, kMaxResults> stored_{};
  std::uint32_t results_ = 0;
};

}  // namespace nanoservo::identify
