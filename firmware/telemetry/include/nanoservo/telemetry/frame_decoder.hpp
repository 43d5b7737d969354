#pragma once
// Decoder for the telemetry byte stream (README.md), for host tools and tests; no heap, so it
// also runs on a target. Feed bytes as they arrive; every 0x00 ends a frame, which is COBS-
// decoded, CRC-checked and parsed. Corrupted, truncated or oversized frames are counted by
// reason and skipped; decoding resumes at the next delimiter.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/telemetry/cobs.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::telemetry {

struct DecodedFrame {
  NumericTag numeric = NumericTag::kF32;
  std::uint8_t state = 0;
  std::uint8_t fault = 0;
  std::uint16_t channel_mask = 0;
  std::uint32_t sample_index = 0;
  std::uint32_t overflow_count = 0;
  std::uint32_t dac_code = 0;
  std::uint32_t step_cycles = 0;
  std::uint32_t decimation = 1;
  std::array<std::uint32_t, kChannelCount> channels{};  // unselected channels are 0

  constexpr bool has(Channel c) const { return (channel_mask & channel_bit(c)) != 0; }
  constexpr std::uint32_t raw(Channel c) const { return channels[static_cast<std::size_t>(c)]; }
  constexpr float as_float(Channel c) const { return std::bit_cast<float>(raw(c)); }
  constexpr std::int32_t as_int(Channel c) const { return static_cast<std::int32_t>(raw(c)); }
};

struct DecoderStats {
  std::uint32_t frames_ok = 0;
  std::uint32_t bad_cobs = 0;         // code byte past the end / stray zero
  std::uint32_t bad_crc = 0;          // CRC-32 mismatch
  std::uint32_t bad_format = 0;       // type, version, reserved or length inconsistent with mask
  std::uint32_t oversized = 0;        // more bytes than any valid frame before a delimiter
  std::uint32_t empty = 0;            // 0x00 right after 0x00 (idle line, resync)
  std::uint32_t missing_records = 0;  // records missing between good frames (any cause)
  std::uint32_t device_overflow = 0;  // latest overflow count reported by the device
};

// A channel in physical units: µm for r, y, y_d, y_lin, e; V for the voltages; cycles and counts
// as numbers. Q31 frames need the ControllerScaling of the running coefficients (controller.bin).
constexpr double physical_value(const DecodedFrame& f, Channel c, const ControllerScaling& s) {
  const auto index = static_cast<std::size_t>(c);
  if (index >= static_cast<std::size_t>(Channel::kCyclesEncoder)) {
    return c == Channel::kEncoderCount ? static_cast<double>(f.as_int(c))
                                       : static_cast<double>(f.raw(c));
  }
  if (f.numeric == NumericTag::kF32) return static_cast<double>(f.as_float(c));
  double full_scale = static_cast<double>(s.voltage_full_scale_v);
  if (c == Channel::kE) {
    full_scale = static_cast<double>(s.error_full_scale_um);
  } else if (c == Channel::kR || c == Channel::kY || c == Channel::kYd || c == Channel::kYlin) {
    full_scale = static_cast<double>(s.position_full_scale_um);
  }
  return static_cast<double>(f.as_int(c)) / 2147483648.0 * full_scale;
}

// Parses one COBS-decoded payload. Returns false if it is not a valid frame.
[[nodiscard]] constexpr bool parse_payload(std::span<const std::byte> payload, DecodedFrame& frame,
                                           bool& crc_failed) {
  crc_failed = false;
  if (payload.size() < kFrameHeaderBytes + 4) return false;
  nanoservo::ByteReader r(payload);
  const std::uint8_t type = r.u8();
  const std::uint8_t version = r.u8();
  const std::uint8_t numeric = r.u8();
  frame.state = r.u8();
  frame.fault = r.u8();
  const std::uint8_t reserved = r.u8();
  frame.channel_mask = r.u16();
  frame.sample_index = r.u32();
  frame.overflow_count = r.u32();
  frame.dac_code = r.u32();
  frame.step_cycles = r.u32();
  frame.decimation = r.u32();
  const auto channels = static_cast<std::size_t>(std::popcount(frame.channel_mask));
  if (payload.size() != kFrameHeaderBytes + 4 * channels + 4) return false;
  const std::size_t body = payload.size() - 4;
  nanoservo::ByteReader crc_reader(payload.subspan(body));
  if (nanoservo::crc32(payload.first(body)) != crc_reader.u32()) {
    crc_failed = true;
    return false;
  }
  if (type != kFrameTypeSample || version != kProtocolVersion || numeric > 1 || reserved != 0 ||
      frame.decimation == 0) {
    return false;
  }
  frame.numeric = static_cast<NumericTag>(numeric);
  frame.channels = {};
  for (std::size_t i = 0; i < kChannelCount; ++i) {
    if ((frame.channel_mask & (1U << i)) != 0U) frame.channels[i] = r.u32();
  }
  return !r.truncated();
}

class FrameDecoder {
 public:
  // Feeds one byte. Returns true when it completed a valid frame, available from frame().
  bool feed(std::byte b) {
    if (b != std::byte{0}) {
      if (size_ < buffer_.size()) {
        buffer_[size_++] = b;
      } else {
        overflowed_ = true;
      }
      return false;
    }
    const bool good = finish();
    size_ = 0;
    overflowed_ = false;
    return good;
  }

  // Feeds a chunk; calls on_frame(const DecodedFrame&) for every valid frame in it.
  template <class OnFrame>
  void feed(std::span<const std::byte> bytes, OnFrame&& on_frame) {
    for (const std::byte b : bytes) {
      if (feed(b)) on_frame(frame_);
    }
  }

  const DecodedFrame& frame() const { return frame_; }
  const DecoderStats& stats() const { return stats_; }

 private:
  bool finish() {
    if (size_ == 0 && !overflowed_) {
      ++stats_.empty;
      return false;
    }
    if (overflowed_) {
      ++stats_.oversized;
      return false;
    }
    std::array<std::byte, kMaxPayloadBytes> payload{};
    const std::ptrdiff_t n =
        cobs::decode(std::span<const std::byte>(buffer_.data(), size_), payload);
    if (n < 0) {
      ++stats_.bad_cobs;
      return false;
    }
    DecodedFrame frame;
    bool crc_failed = false;
    if (!parse_payload(std::span<const std::byte>(payload.data(), static_cast<std::size_t>(n)),
                       frame, crc_failed)) {
      ++(crc_failed ? stats_.bad_crc : stats_.bad_format);
      return false;
    }
    if (have_last_ && frame.decimation == frame_.decimation) {
      // Records are decimation samples apart; a larger gap means records were lost, either
      // dropped on the device (overflow) or corrupted on the line.
      const std::uint32_t gap = frame.sample_index - frame_.sample_index;
      if (gap > frame.decimation) stats_.missing_records += gap / frame.decimation - 1U;
    }
    frame_ = frame;
    have_last_ = true;
    stats_.device_overflow = frame.overflow_count;
    ++stats_.frames_ok;
    return true;
  }

  std::array<std::byte, kMaxFrameBytes> buffer_{};
  std::size_t size_ = 0;
  bool overflowed_ = false;
  DecodedFrame frame_{};
  bool have_last_ = false;
  DecoderStats stats_{};
};

}  // namespace nanoservo::telemetry
