#pragma once
// Excitation<Format>: the per-tick half of the identify mode (firmware/identify/README.md): the
// stepped sine, the bias and its ramps, and the lock-in (lock_in.hpp) fed with the tick's drive
// and position.
//
// A segment is one frequency at one amplitude: settle_samples of excitation that are not
// integrated (the plant's transient dies out), then `blocks` blocks of block_samples, each an
// integer number of periods (the frequency is m·fs/B exactly, identify_plan.hpp), so the DFT
// of a block has no leakage. settle_samples is a multiple of block_samples, so a segment ends
// at an integer number of periods: the sine ends at phase 0 as it started, the drive returns
// to the bias without a step. After its last sample the sine is off (the drive is the bias)
// until the main loop starts the next segment.
//
// Open loop: code = bias + round(A·sin φ) in DAC codes (the controller does not run). Closed
// loop: the excitation is the test signal d of TrackingController::step(r, y, d), added at the
// plant input ahead of the saturation, and the drive u the lock-in sees is the DAC code the
// controller produced.
//
// Constant time: every tick runs the sine, the ramp and the schedule as masks and selects; the
// lock-in runs while integrating (the most expensive tick, the one `nanoservo bench` counts).
// Taking over a segment or ramp the main loop handed over (start(), ramp_to()) is a copy of a
// few words at the next tick: the main loop writes `pending_` and then publishes it with a
// release store, so the ISR never reads a half-written segment.
#include <atomic>
#include <cstdint>

#include "nanoservo/identify/lock_in.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/reference/phase_accumulator.hpp"
#include "nanoservo/reference/unit_waveforms.hpp"

namespace nanoservo::identify {

struct Segment {
  std::uint64_t increment = 0;          // phase per sample, round(2^64·m/B)
  std::int32_t amplitude_codes_q8 = 0;  // open loop: A in DAC codes · 2^8
  float amplitude_per_unit_v = 0.0F;    // closed loop, F32: A·2^-31
  std::int32_t amplitude_q31 = 0;       // closed loop, Q31: A / voltage full scale
  std::uint32_t settle_samples = 0;     // a multiple of block_samples
  std::uint32_t block_samples = kMinBlockSamples;
  std::uint32_t blocks = 0;
};

template <NumericFormat Format>
class Excitation {
 public:
  using Sample = typename Format::Sample;
  static constexpr unsigned kBiasFractionBits = 16;

  // Between samples, when the supervisor enters tracking: the bias starts at the code the DAC
  // holds, no segment runs.
  void begin(std::uint32_t code) {
    bias_ = static_cast<std::int64_t>(code) << kBiasFractionBits;
    target_ = bias_;
    ramp_left_ = 0;
    n_ = total_ = 0;
    segment_ = Segment{};
    pending_seq_.store(taken_seq_, std::memory_order_relaxed);
  }

  // Main loop: start `segment` at the next tick (phase 0, the lock-in restarted).
  void start(const Segment& segment) {
    pending_ = Pending{segment, true, 0, 0, 0};
    pending_seq_.store(taken_seq_ + 1U, std::memory_order_release);
  }
  // Main loop: ramp the bias linearly to `code` in `samples` ≥ 1 samples (open loop).
  void ramp_to(std::uint32_t code, std::uint32_t samples) {
    const std::int64_t target = static_cast<std::int64_t>(code) << kBiasFractionBits;
    pending_ = Pending{Segment{}, false, target, (target - bias_) / samples, samples};
    pending_seq_.store(taken_seq_ + 1U, std::memory_order_release);
  }

  // Per tick, open loop: the DAC code of this tick.
  [[gnu::always_inline]] std::uint32_t open_loop_code(std::int32_t counts) {
    const std::int32_t unit = begin_tick();
    const std::int64_t exc =
        (std::int64_t{segment_.amplitude_codes_q8} * unit + (std::int64_t{1} << 38)) >> 39;
    const std::int64_t code = (bias_ >> kBiasFractionBits) + exc;
    const auto clamped = static_cast<std::uint32_t>(code < 0 ? 0 : code);
    end_tick(clamped, counts);
    return clamped;
  }

  // Per tick, closed loop: the test signal d of this tick, then observe() with the code the
  // controller made of it.
  [[gnu::always_inline]] Sample injection() { return sample_of(begin_tick()); }
  [[gnu::always_inline]] void observe(std::uint32_t code, std::int32_t counts) {
    end_tick(code, counts);
  }

  // Main loop: a segment or ramp handed over that the ISR has not taken yet (until it has, the
  // lock-in still shows the previous segment's blocks).
  bool handing_over() const { return pending_seq_.load(std::memory_order_acquire) != taken_seq_; }
  // Main loop.
  bool idle() const {
    return pending_seq_.load(std::memory_order_acquire) == taken_seq_ && n_ >= total_ &&
           ramp_left_ == 0;
  }
  const LockIn& lock_in() const { return lock_in_; }
  std::uint32_t bias_code() const { return static_cast<std::uint32_t>(bias_ >> kBiasFractionBits); }

 private:
  struct Pending {
    Segment segment{};
    bool has_segment = false;
    std::int64_t target = 0;
    std::int64_t step = 0;
    std::uint32_t ramp_samples = 0;
  };

  [[gnu::always_inline]] std::int32_t begin_tick() {
    if (pending_seq_.load(std::memory_order_acquire) != taken_seq_) take_pending();
    const auto ramping = static_cast<std::int64_t>(ramp_left_ != 0U);
    bias_ = ramping != 0 ? bias_ + pending_step_ : target_;
    ramp_left_ -= static_cast<std::uint32_t>(ramping);
    const auto running = static_cast<std::int32_t>(n_ < total_);
    return reference::unit_sine_q31_inline(phase_.phase32()) & -running;
  }

  [[gnu::always_inline]] void end_tick(std::uint32_t code, std::int32_t counts) {
    const bool first = n_ == 0U;
    u_ref_ = first ? static_cast<std::int32_t>(code) : u_ref_;
    y_ref_ = first ? counts : y_ref_;
    if (n_ >= segment_.settle_samples && n_ < total_) {
      lock_in_.accumulate(phase_.phase32(), static_cast<std::int32_t>(code) - u_ref_,
                          counts - y_ref_);
    }
    phase_.step();
    n_ += static_cast<std::uint32_t>(n_ < total_);
  }

  void take_pending() {
    taken_seq_ = pending_seq_.load(std::memory_order_acquire);
    if (pending_.has_segment) {
      segment_ = pending_.segment;
      n_ = 0;
      total_ = segment_.settle_samples + segment_.blocks * segment_.block_samples;
      phase_.set(0, segment_.increment);
      lock_in_.restart(segment_.block_samples);
    } else {
      target_ = pending_.target;
      pending_step_ = pending_.step;
      ramp_left_ = pending_.ramp_samples;
    }
  }

  Sample sample_of(std::int32_t unit) const {
    if constexpr (std::same_as<Format, Q31>) {
      const std::int64_t product =
          std::int64_t{segment_.amplitude_q31} * unit + (std::int64_t{1} << 30);
      return static_cast<std::int32_t>(product >> 31);
    } else {
      return static_cast<float>(unit) * segment_.amplitude_per_unit_v;
    }
  }

  LockIn lock_in_{};
  Segment segment_{};
  reference::PhaseAccumulator phase_{};
  std::uint32_t n_ = 0;      // samples of the segment so far
  std::uint32_t total_ = 0;  // settle + blocks·block_samples
  std::int32_t u_ref_ = 0;   // the drive and position at the segment's first tick
  std::int32_t y_ref_ = 0;
  std::int64_t bias_ = 0;  // DAC code · 2^16
  std::int64_t target_ = 0;
  std::int64_t pending_step_ = 0;
  std::uint32_t ramp_left_ = 0;
  Pending pending_{};
  std::atomic<std::uint32_t> pending_seq_{0};
  std::uint32_t taken_seq_ = 0;
};

}  // namespace nanoservo::identify
