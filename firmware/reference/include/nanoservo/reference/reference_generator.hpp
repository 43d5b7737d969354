#pragma once
// Reference r(t) for tracking: A·w(2πft + φ) + offset, w a unit sine, triangle or periodic
// table (AFM-style scans), with linear start and stop ramps.
//
// The triangle is the fast axis of a raster scan: one scan line per half period, peak to peak
// 2A, its turn-arounds optionally rounded (turnaround_fraction, unit_rounded_triangle_q31) so
// the drive the stage needs stays bounded. The slow axis of a raster (one line pitch per line)
// belongs to a second axis, which this single-axis stage does not have (sim/README.md,
// "Triangle and raster references").
//
//   r[n] = rest + env[n]·((offset − rest) + A·w(phase[n]))
//
// phase[n] comes from a 64-bit PhaseAccumulator (phase_accumulator.hpp: no drift over hours),
// w from the integer unit waveforms (unit_waveforms.hpp: bit-identical on host and MCUs, sine
// error ≤ 2.95e-7 of A). env ramps linearly 0 → 1 over ramp_samples after start() and 1 → 0
// after stop(), so the reference leaves and returns to `rest` (e.g. the position held while
// arming) without a step; with rest = offset only the oscillation is faded in and out.
//
// F32: r in µm, computed in float32 from the Q31 unit values (int → float conversion, then
// fixed-order multiply/add; -ffp-contract=off keeps it bit-identical on host and Cortex-M4F).
// Q31: r as a fraction of position_full_scale_um (ControllerScaling), integer arithmetic only,
// rounding to nearest (ties up) in each product; |offset| + |A| and |rest| must be below the
// full scale, so no sum can saturate.
//
// next() is constant time for a given configuration and runs in the control ISR; configure(),
// start() and stop() run between samples.
#include <array>
#include <cstdint>
#include <span>
#include <type_traits>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/base/float_bits.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/reference/phase_accumulator.hpp"
#include "nanoservo/reference/unit_waveforms.hpp"

namespace nanoservo::reference {

enum class Waveform : std::uint8_t { kSine = 0, kTriangle = 1, kTable = 2 };

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] ReferenceStatus : std::uint8_t;
enum class ReferenceStatus : std::uint8_t {
  kOk = 0,
  kNonFinite,       // a configuration value is NaN or infinite
  kBadSampleRate,   // sample rate not > 0
  kBadFrequency,    // frequency outside [0, fs/2]
  kBadTable,        // kTable with fewer than 2 or more than kMaxTablePoints points
  kOutOfFullScale,  // Q31: |offset| + |A| or |rest| not below the position full scale
  kBadFullScale,    // Q31: position full scale not > 0
  kBadTurnaround,   // kTriangle: turnaround_fraction outside [0, 1]
};

enum class EnvelopeState : std::uint8_t { kStopped = 0, kRampingUp, kRunning, kRampingDown };

inline constexpr std::size_t kMaxTablePoints = 1024;

struct ReferenceConfig {
  Waveform waveform = Waveform::kSine;
  float amplitude_um = 0.0F;
  float offset_um = 0.0F;
  float rest_um = 0.0F;  // where the reference sits when stopped
  float frequency_hz = 0.0F;
  float phase_rad = 0.0F;  // φ: phase at start()
  float sample_rate_hz = static_cast<float>(kControlRateHz);
  std::uint32_t ramp_samples = 2000;      // 0: start and stop are steps
  float position_full_scale_um = 128.0F;  // Q31 only (ControllerScaling)
  // kTriangle: the share ρ of each scan line spent rounding its two turn-arounds
  // (unit_rounded_triangle_q31); 0 is the sharp triangle.
  float turnaround_fraction = 0.0F;
};

template <NumericFormat Format>
class ReferenceGenerator {
 public:
  using Sample = typename Format::Sample;

  // `table` (kTable only): Q31 unit values, one period, evenly spaced; copied.
  constexpr ReferenceStatus configure(const ReferenceConfig& config,
                                      std::span<const std::int32_t> table = {}) {
    const ReferenceStatus status = check(config, table);
    if (status != ReferenceStatus::kOk) return status;
    config_ = config;
    table_size_ = 0;
    if (config.waveform == Waveform::kTable) {
      for (std::size_t i = 0; i < table.size(); ++i) table_[i] = table[i];
      table_size_ = static_cast<std::uint32_t>(table.size());
    }
    const double ratio =
        static_cast<double>(config.frequency_hz) / static_cast<double>(config.sample_rate_hz);
    constexpr double kTwoPi = 6.283185307179586476925;
    start_phase_ = PhaseAccumulator::phase_for(static_cast<double>(config.phase_rad) / kTwoPi);
    phase_.set(start_phase_, PhaseAccumulator::increment_for(ratio));
    triangle_ = triangle_shape(static_cast<double>(config.turnaround_fraction));
    if constexpr (std::is_same_v<Format, Q31>) {
      const double fs = static_cast<double>(config.position_full_scale_um);
      amplitude_ = to_q31(static_cast<double>(config.amplitude_um) / fs);
      rest_ = to_q31(static_cast<double>(config.rest_um) / fs);
      swing_base_ = to_q31(static_cast<double>(config.offset_um) / fs) - std::int64_t{rest_};
    } else {
      amplitude_ = config.amplitude_um;
      rest_ = config.rest_um;
      swing_base_ = config.offset_um - config.rest_um;
    }
    ramp_step_ =
        config.ramp_samples == 0
            ? kQ31Max
            : static_cast<std::int32_t>(kQ31Max / static_cast<std::int64_t>(config.ramp_samples));
    state_ = EnvelopeState::kStopped;
    ramp_position_ = 0;
    configured_ = true;
    return ReferenceStatus::kOk;
  }

  // Moves the rest position (e.g. to the measured position before a start ramp); only while
  // stopped, so the output cannot jump. Returns false otherwise or if out of full scale (Q31).
  constexpr bool set_rest(Sample rest) {
    if (!configured_ || state_ != EnvelopeState::kStopped) return false;
    if constexpr (std::is_same_v<Format, Q31>) {
      if (rest == -kQ31Max - 1) return false;
      swing_base_ = swing_base_ + std::int64_t{rest_} - std::int64_t{rest};
    } else {
      if (!is_finite(rest)) return false;
      swing_base_ = (config_.offset_um - rest);
    }
    rest_ = rest;
    return true;
  }

  // Starts (or resumes a stop ramp as a start ramp). From kStopped the phase restarts at φ.
  constexpr void start() {
    if (!configured_) return;
    if (state_ == EnvelopeState::kStopped) phase_.set_phase(start_phase_);
    state_ = config_.ramp_samples == 0 ? EnvelopeState::kRunning : EnvelopeState::kRampingUp;
    if (state_ == EnvelopeState::kRunning) ramp_position_ = config_.ramp_samples;
  }

  constexpr void stop() {
    if (state_ == EnvelopeState::kStopped) return;
    state_ = config_.ramp_samples == 0 ? EnvelopeState::kStopped : EnvelopeState::kRampingDown;
    if (state_ == EnvelopeState::kStopped) ramp_position_ = 0;
  }

  // Stops at once (envelope 0, output = rest): for faults and disarming, where the supervisor
  // ramps the actuator instead.
  constexpr void halt() {
    state_ = EnvelopeState::kStopped;
    ramp_position_ = 0;
  }

  // The reference for this sample; then advances one sample. While running (the envelope at
  // its top, where it stays for all but the ramps) the envelope needs neither its tests nor its
  // advance: running_value() is value() with the envelope kQ31Max, the same bits.
  constexpr Sample next() {
    if (state_ == EnvelopeState::kRunning) {
      const Sample r = running_value();
      phase_.step();
      return r;
    }
    const Sample r = value();
    phase_.step();
    advance_envelope(1);
    return r;
  }

  // Advances n samples without producing them; bit-identical to n calls of next().
  constexpr void advance(std::uint64_t samples) {
    phase_.advance(samples);
    advance_envelope(samples);
  }

  // The reference for the current sample, without advancing.
  constexpr Sample value() const {
    const std::int32_t unit = unit_value(phase_.phase32());
    const std::int32_t envelope = envelope_q31();
    if constexpr (std::is_same_v<Format, Q31>) {
      return q31_reference(unit, envelope);
    } else {
      const float w = static_cast<float>(unit) * kQ31Unit;
      const float env = static_cast<float>(envelope) * kQ31Unit;
      return rest_ + env * (swing_base_ + amplitude_ * w);
    }
  }

  // value() in kRunning, where envelope_q31() is kQ31Max (ramp_position_ = ramp_samples: the
  // ramp up ends there, and start() sets it when there is no ramp). F32: float(2^31 − 1) rounds
  // to 2^31, so env is exactly 1.0F and env · x = x for every x, also flushed subnormals (the
  // sum below sees x as 0 either way). Q31: the same rounding product as value().
  constexpr Sample running_value() const {
    const std::int32_t unit = unit_value(phase_.phase32());
    if constexpr (std::is_same_v<Format, Q31>) {
      return q31_reference(unit, kQ31Max);
    } else {
      static_assert(static_cast<float>(kQ31Max) * kQ31Unit == 1.0F);
      const float w = static_cast<float>(unit) * kQ31Unit;
      return rest_ + (swing_base_ + amplitude_ * w);
    }
  }

  // Envelope 0 .. 2^31 − 1 (Q31): k·⌊(2^31 − 1)/ramp⌋ at ramp position k < ramp, exactly
  // 2^31 − 1 at k = ramp. A multiply, not a division, so the ISR needs no 64-bit divide.
  constexpr std::int32_t envelope_q31() const {
    if (ramp_position_ >= config_.ramp_samples) {
      return state_ == EnvelopeState::kStopped ? 0 : kQ31Max;
    }
    return static_cast<std::int32_t>(static_cast<std::int64_t>(ramp_position_) * ramp_step_);
  }

  constexpr EnvelopeState state() const { return state_; }
  constexpr bool configured() const { return configured_; }
  constexpr const PhaseAccumulator& phase() const { return phase_; }
  constexpr const ReferenceConfig& config() const { return config_; }

  // The checks configure() applies, without changing anything.
  static constexpr ReferenceStatus check(const ReferenceConfig& c,
                                         std::span<const std::int32_t> table = {}) {
    const float values[] = {c.amplitude_um,           c.offset_um,          c.rest_um,
                            c.frequency_hz,           c.phase_rad,          c.sample_rate_hz,
                            c.position_full_scale_um, c.turnaround_fraction};
    for (const float v : values) {
      if (!is_finite(v)) return ReferenceStatus::kNonFinite;
    }
    if (!(c.sample_rate_hz > 0.0F)) return ReferenceStatus::kBadSampleRate;
    if (!(c.frequency_hz >= 0.0F) || c.frequency_hz > 0.5F * c.sample_rate_hz) {
      return ReferenceStatus::kBadFrequency;
    }
    if (c.waveform == Waveform::kTable && (table.size() < 2 || table.size() > kMaxTablePoints)) {
      return ReferenceStatus::kBadTable;
    }
    if (!(c.turnaround_fraction >= 0.0F) || c.turnaround_fraction > 1.0F) {
      return ReferenceStatus::kBadTurnaround;
    }
    if constexpr (std::is_same_v<Format, Q31>) {
      if (!(c.position_full_scale_um > 0.0F)) return ReferenceStatus::kBadFullScale;
      const float magnitude = abs(c.offset_um) + abs(c.amplitude_um);
      if (!(magnitude < c.position_full_scale_um) || !(abs(c.rest_um) < c.position_full_scale_um)) {
        return ReferenceStatus::kOutOfFullScale;
      }
    }
    return ReferenceStatus::kOk;
  }

 private:
  static constexpr float kQ31Unit = 4.656612873077392578125e-10F;  // 2^-31, exact

  // Q31: rest + envelope · (offset + A·w), the unit waveform w and the envelope in Q31.
  constexpr std::int32_t q31_reference(
      std::int32_t unit, std::int32_t envelope) const requires std::is_same_v<Format, Q31> {
    const std::int64_t swing = swing_base_ + multiply_q31(amplitude_, unit);
    // |swing| < 2^32 and envelope < 2^31: the product fits in 63 bits. r is a convex
    // combination of rest and offset + A·w, so the clamp only absorbs rounding at the edge.
    const std::int64_t r = std::int64_t{rest_} + multiply_q31(envelope, swing);
    return static_cast<std::int32_t>(r > kQ31Max ? kQ31Max : (r < -kQ31Max ? -kQ31Max : r));
  }

  static constexpr float abs(float v) { return v < 0.0F ? -v : v; }

  static constexpr std::int32_t to_q31(double fraction) {
    const double scaled = fraction * 2147483648.0;
    const double rounded = scaled < 0.0 ? scaled - 0.5 : scaled + 0.5;
    if (rounded >= 2147483647.0) return kQ31Max;
    if (rounded <= -2147483648.0) return -kQ31Max - 1;
    return static_cast<std::int32_t>(rounded);
  }

  // a·b·2^-31 rounded to nearest, ties up. |a| ≤ 2^31, |b| < 2^32.
  static constexpr std::int64_t multiply_q31(std::int64_t a, std::int64_t b) {
    return (a * b + (std::int64_t{1} << 30)) >> 31;
  }

  constexpr std::int32_t unit_value(std::uint32_t phase) const {
    switch (config_.waveform) {
      case Waveform::kTriangle:
        // Fixed by the configuration, so the sample's cost is too.
        if (triangle_.half_blend != 0U) return unit_rounded_triangle_q31(phase, triangle_);
        return unit_triangle_q31(phase);
      case Waveform::kTable:
        return unit_table_q31(table_.data(), table_size_, phase);
      case Waveform::kSine:
        break;
    }
    return unit_sine_q31_inline(phase);  // once per sample in the ISR: inlined
  }

  constexpr void advance_envelope(std::uint64_t samples) {
    const std::uint64_t ramp = config_.ramp_samples;
    if (state_ == EnvelopeState::kRampingUp) {
      const std::uint64_t position = ramp_position_ + samples;
      ramp_position_ = static_cast<std::uint32_t>(position < ramp ? position : ramp);
      if (ramp_position_ == ramp) state_ = EnvelopeState::kRunning;
    } else if (state_ == EnvelopeState::kRampingDown) {
      ramp_position_ =
          static_cast<std::uint32_t>(samples < ramp_position_ ? ramp_position_ - samples : 0U);
      if (ramp_position_ == 0) state_ = EnvelopeState::kStopped;
    }
  }

  // Q31: amplitude, rest as int32 fractions; swing_base = offset − rest (int64, no overflow).
  using Stored = std::conditional_t<std::is_same_v<Format, Q31>, std::int64_t, float>;
  ReferenceConfig config_{};
  PhaseAccumulator phase_{};
  std::uint64_t start_phase_ = 0;
  TriangleShape triangle_{};
  std::array<std::int32_t, kMaxTablePoints> table_{};
  std::uint32_t table_size_ = 0;
  Stored amplitude_{};
  Sample rest_{};
  Stored swing_base_{};
  std::uint32_t ramp_position_ = 0;
  std::int32_t ramp_step_ = kQ31Max;
  EnvelopeState state_ = EnvelopeState::kStopped;
  bool configured_ = false;
};

}  // namespace nanoservo::reference
