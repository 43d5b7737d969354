#pragma once
// Per-sample telemetry record and its frame encoding (byte layout: README.md next to this file).
// The ISR captures every signal into a fixed-size record (constant time); the consumer writes
// only the signals selected by the mask into the frame.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/control/signals.hpp"
#include "nanoservo/telemetry/cobs.hpp"

namespace nanoservo::telemetry {

// Selectable channels. 0..9 are the signals of Fig. 3 (LoopSignals order); 10..14 are the
// cycle counts of the step's stages (ServoApp), then the DAC code and the encoder count.
enum class Channel : std::uint8_t {
  kR = 0,
  kY,
  kYd,
  kYlin,
  kE,
  kUlin,
  kUd,
  kU,
  kUm,
  kUtilde,
  kCyclesEncoder,    // read encoder + convert
  kCyclesChecks,     // supervisor checks
  kCyclesReference,  // reference sample
  kCyclesControl,    // controller step
  kCyclesOutput,     // DAC code, write, latch
  kEncoderCount,     // raw encoder count (int32)
};

inline constexpr std::size_t kChannelCount = 16;
inline constexpr std::uint16_t kLoopSignalsMask = 0x03FF;
inline constexpr std::uint16_t kStageCyclesMask = 0x7C00;
inline constexpr std::uint16_t kAllChannelsMask = 0xFFFF;

constexpr std::uint16_t channel_bit(Channel c) {
  return static_cast<std::uint16_t>(1U << static_cast<unsigned>(c));
}

enum class NumericTag : std::uint8_t { kF32 = 0, kQ31 = 1 };

struct Record {
  std::uint32_t sample_index = 0;  // control samples since boot (wraps at 2^32)
  std::uint32_t dac_code = 0;
  std::uint32_t step_cycles = 0;  // cycle counter, start of step to telemetry push
  std::uint8_t state = 0;         // supervisor::State
  std::uint8_t fault = 0;         // supervisor::FaultCode (latched)
  std::array<std::uint32_t, kChannelCount> channels{};  // raw bits: float or int32 or count
};

template <class Sample>
constexpr std::uint32_t raw_bits(Sample value) {
  if constexpr (sizeof(Sample) == 4 && !std::is_integral_v<Sample>) {
    return std::bit_cast<std::uint32_t>(value);
  } else {
    return static_cast<std::uint32_t>(value);
  }
}

template <class Sample>
constexpr void capture_signals(const LoopSignals<Sample>& s, Record& record) {
  const Sample values[10] = {s.r, s.y, s.y_d, s.y_lin, s.e, s.u_lin, s.u_d, s.u, s.u_m, s.u_tilde};
  for (std::size_t i = 0; i < 10; ++i) record.channels[i] = raw_bits(values[i]);
}

// Frame layout constants (README.md).
inline constexpr std::uint8_t kFrameTypeSample = 0x01;
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kFrameHeaderBytes = 28;
inline constexpr std::size_t kMaxPayloadBytes = kFrameHeaderBytes + 4 * kChannelCount + 4;
// COBS-encoded payload plus the 0x00 delimiter.
inline constexpr std::size_t kMaxFrameBytes = cobs::max_encoded_size(kMaxPayloadBytes) + 1;

struct FrameMeta {
  NumericTag numeric = NumericTag::kF32;
  std::uint16_t channel_mask = kLoopSignalsMask;
  std::uint32_t overflow_count = 0;  // records dropped so far (ring full)
  std::uint32_t decimation = 1;      // samples between records
};

// Serializes `record` (selected channels only), appends the CRC, COBS-encodes it into `out` and
// terminates it with 0x00. Returns the frame size, or 0 if `out` is too small.
constexpr std::size_t encode_frame(const Record& record, const FrameMeta& meta,
                                   std::span<std::byte> out) {
  std::array<std::byte, kMaxPayloadBytes> payload{};
  nanoservo::ByteWriter w(payload);
  w.u8(kFrameTypeSample);
  w.u8(kProtocolVersion);
  w.u8(static_cast<std::uint8_t>(meta.numeric));
  w.u8(record.state);
  w.u8(record.fault);
  w.u8(0);
  w.u16(meta.channel_mask);
  w.u32(record.sample_index);
  w.u32(meta.overflow_count);
  w.u32(record.dac_code);
  w.u32(record.step_cycles);
  w.u32(meta.decimation);
  for (std::size_t i = 0; i < kChannelCount; ++i) {
    if ((meta.channel_mask & (1U << i)) != 0U) w.u32(record.channels[i]);
  }
  w.u32(nanoservo::crc32(w.written()));
  if (out.empty()) return 0;
  const std::size_t encoded = cobs::encode(w.written(), out.first(out.size() - 1));
  if (encoded == 0) return 0;
  out[encoded] = std::byte{0};
  return encoded + 1;
}

}  // namespace nanoservo::telemetry
