#pragma once
// The excitation plan of the identify mode (firmware/identify/README.md) and its checks: what
// the host loads over the link (identify-plan, identify-frequencies) and what the board refuses
// before anything moves.
//
// Timing of a point at frequency f (loop rate fs): a block holds m = max(1, ⌈block_s·f⌉)
// periods in B = round(m·fs/f) samples, and the frequency measured is f' = m·fs/B exactly
// (|f' − f|/f ≤ 1/(2B): 0.125 % at B = 400), so every block is an integer number of periods.
// Settling: S = ⌈max(settle_s·fs, settle_periods·fs/f') / B⌉·B samples before the first block.
// A segment (one point at one amplitude) lasts S + blocks·B samples.
#include <array>
#include <cmath>
#include <cstdint>

#include "nanoservo/identify/lock_in.hpp"
#include "nanoservo/reference/phase_accumulator.hpp"

namespace nanoservo::identify {

inline constexpr std::size_t kMaxPoints = 64;
inline constexpr std::uint8_t kMinBlocks = 2;  // the noise estimate needs a scatter
inline constexpr std::uint8_t kMaxBlocks = 32;

struct PlanHeader {
  std::uint8_t closed_loop = 0;      // 0: open loop about the bias; 1: an armed controller
  float bias_v = 0.0F;               // open loop: the DAC voltage the sine is about
  float amplitude_v = 0.0F;          // the first amplitude, > 0
  float amplitude2_v = 0.0F;         // the linearity check's second amplitude, 0: none
  float dc_gain_um_per_v = 0.0F;     // the host's expected static gain (travel check)
  float peak_gain_um_per_v = 0.0F;   // the host's bound of |G| over the plan (travel check)
  float settle_s = 0.0F;             // at least this long not integrated at each segment's start
  std::uint16_t settle_periods = 0;  // and at least this many periods
  float block_s = 0.0F;              // a block at least this long
  std::uint8_t blocks = 0;           // blocks per segment
  float ramp_s = 0.0F;               // the bias ramp up before and down after, open loop
  std::uint8_t points = 0;           // frequencies, 1 … kMaxPoints
};

struct Plan {
  PlanHeader header{};
  std::array<float, kMaxPoints> frequency_hz{};
  std::uint32_t received = 0;  // frequencies loaded so far (identify-frequencies, in order)
};

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] PlanError : std::uint8_t;
enum class PlanError : std::uint8_t {
  kOk = 0,
  kBadHeader,     // points, blocks, times or gains out of range, or not finite
  kIncomplete,    // fewer frequencies loaded than announced
  kBadFrequency,  // not finite, not strictly increasing, or outside [fs/2^16, fs/4]
  kBadAmplitude,  // amplitude not > 0, second amplitude negative or not finite
  kDacRange,      // bias ± amplitude leaves the DAC's (open loop) or the controller's range
  kTravel,        // the expected position leaves the supervisor's travel limits
  kBlockTooLong,  // a block or a segment above the lock-in's limits
};

constexpr const char* to_string(PlanError e) {
  switch (e) {
    case PlanError::kOk:
      return "ok";
    case PlanError::kBadHeader:
      return "points, blocks, times or gains out of range";
    case PlanError::kIncomplete:
      return "fewer frequencies loaded than the plan announces";
    case PlanError::kBadFrequency:
      return "frequencies not finite, not strictly increasing or outside [fs/65536, fs/4]";
    case PlanError::kBadAmplitude:
      return "amplitude not positive";
    case PlanError::kDacRange:
      return "excitation beyond the drive range";
    case PlanError::kTravel:
      return "excitation beyond the travel";
    case PlanError::kBlockTooLong:
      return "a block or a settling time beyond the lock-in's limits";
  }
  return "unknown plan error";
}

struct PointTiming {
  std::uint32_t periods_per_block = 0;  // m
  std::uint32_t block_samples = 0;      // B
  std::uint32_t settle_samples = 0;     // S
  std::uint64_t increment = 0;          // round(2^64·m/B)
  double frequency_hz = 0.0;            // m·fs/B
};

constexpr bool finite(float v) {
  return v == v && v < 3.0e38F && v > -3.0e38F;
}

inline PlanError check_header(const PlanHeader& h, double fs) {
  for (const float v : {h.bias_v, h.amplitude_v, h.amplitude2_v, h.dc_gain_um_per_v,
                        h.peak_gain_um_per_v, h.settle_s, h.block_s, h.ramp_s}) {
    if (!finite(v)) return PlanError::kBadHeader;
  }
  if (h.closed_loop > 1 || h.points == 0 || h.points > kMaxPoints || h.blocks < kMinBlocks ||
      h.blocks > kMaxBlocks || !(h.settle_s >= 0.0F) || !(h.settle_s <= 10.0F) ||
      !(h.dc_gain_um_per_v >= 0.0F) || !(h.peak_gain_um_per_v >= h.dc_gain_um_per_v) ||
      !(h.ramp_s > 0.0F) || !(h.ramp_s <= 10.0F)) {
    return PlanError::kBadHeader;
  }
  const double block = static_cast<double>(h.block_s) * fs;
  if (!(block >= kMinBlockSamples) || !(block <= kMaxBlockSamples / 2)) {
    return PlanError::kBadHeader;
  }
  if (!(h.amplitude_v > 0.0F) || !(h.amplitude2_v >= 0.0F)) return PlanError::kBadAmplitude;
  return PlanError::kOk;
}

inline PointTiming point_timing(const PlanHeader& h, float frequency_hz, double fs) {
  PointTiming t;
  const double f = frequency_hz;
  const double periods = std::ceil(static_cast<double>(h.block_s) * f);
  t.periods_per_block = static_cast<std::uint32_t>(periods < 1.0 ? 1.0 : periods);
  t.block_samples = static_cast<std::uint32_t>(std::floor(t.periods_per_block * fs / f + 0.5));
  t.frequency_hz = t.periods_per_block * fs / t.block_samples;
  const double cycles = static_cast<double>(t.periods_per_block) / t.block_samples;
  t.increment = reference::PhaseAccumulator::increment_for(cycles);
  const double settle_periods = h.settle_periods * fs / t.frequency_hz;
  const double settle = std::fmax(static_cast<double>(h.settle_s) * fs, settle_periods);
  t.settle_samples =
      static_cast<std::uint32_t>(std::ceil(settle / t.block_samples)) * t.block_samples;
  return t;
}

inline PlanError check_frequencies(const Plan& p, double fs) {
  if (p.received < p.header.points) return PlanError::kIncomplete;
  float last = 0.0F;
  for (std::size_t i = 0; i < p.header.points; ++i) {
    const float f = p.frequency_hz[i];
    const auto hz = static_cast<double>(f);
    if (!finite(f) || !(f > last) || !(hz >= fs / kMaxBlockSamples) || !(hz <= fs / 4.0)) {
      return PlanError::kBadFrequency;
    }
    last = f;
    const PointTiming t = point_timing(p.header, f, fs);
    if (t.block_samples < kMinBlockSamples || t.block_samples > kMaxBlockSamples ||
        t.settle_samples > (1U << 24)) {
      return PlanError::kBlockTooLong;
    }
  }
  return PlanError::kOk;
}

// Board time of the whole plan in samples: every segment, both bias ramps.
inline std::uint64_t plan_samples(const Plan& p, double fs) {
  const PlanHeader& h = p.header;
  const std::uint64_t amplitudes = h.amplitude2_v > 0.0F ? 2U : 1U;
  std::uint64_t total =
      2U * static_cast<std::uint64_t>(std::ceil(static_cast<double>(h.ramp_s) * fs));
  for (std::size_t i = 0; i < h.points; ++i) {
    const PointTiming t = point_timing(h, p.frequency_hz[i], fs);
    total += amplitudes * (t.settle_samples + std::uint64_t{h.blocks} * t.block_samples);
  }
  return total;
}

// What the board knows when the plan starts: where the stage is, its limits and range.
struct Envelope {
  double position_um = 0.0;  // the encoder's reading now
  double drive_v = 0.0;      // the DAC's output now (the safe code)
  double travel_min_um = 0.0;
  double travel_max_um = 0.0;
  double drive_min_v = 0.0;  // open loop: the DAC range; closed loop: the controller's σ1, σ2
  double drive_max_v = 0.0;
};

struct EnvelopeCheck {
  PlanError error = PlanError::kOk;
  float value = 0.0F;  // the offending extreme (V or µm)
  float bound = 0.0F;  // the limit it passes
};

// Before anything moves: the drive stays within its range and the expected position (the
// static gain to the bias, the peak gain times the amplitude around it) within the travel.
inline EnvelopeCheck check_envelope(const PlanHeader& h, const Envelope& e) {
  const double amplitude =
      std::fmax(static_cast<double>(h.amplitude_v), static_cast<double>(h.amplitude2_v));
  const double bias = h.closed_loop != 0 ? e.drive_v : static_cast<double>(h.bias_v);
  const double low = bias - amplitude;
  const double high = bias + amplitude;
  if (low < e.drive_min_v) {
    return {PlanError::kDacRange, static_cast<float>(low), static_cast<float>(e.drive_min_v)};
  }
  if (high > e.drive_max_v) {
    return {PlanError::kDacRange, static_cast<float>(high), static_cast<float>(e.drive_max_v)};
  }
  const double center =
      h.closed_loop != 0
          ? e.position_um
          : e.position_um + static_cast<double>(h.dc_gain_um_per_v) * (bias - e.drive_v);
  const double swing = static_cast<double>(h.peak_gain_um_per_v) * amplitude;
  if (center - swing < e.travel_min_um) {
    return {PlanError::kTravel, static_cast<float>(center - swing),
            static_cast<float>(e.travel_min_um)};
  }
  if (center + swing > e.travel_max_um) {
    return {PlanError::kTravel, static_cast<float>(center + swing),
            static_cast<float>(e.travel_max_um)};
  }
  return {};
}

}  // namespace nanoservo::identify
