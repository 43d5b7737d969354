#pragma once
// The host's side of the line: the device's byte stream carries telemetry frames (type 0x01)
// and responses (type 0x03) interleaved, whole frames each; StreamSplitter separates them by
// the type byte and checks each with its own parser. No heap: it serves host tools, tests and
// a board that talks to another.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::link {

// A response, copied out of the decoder so it outlives the next byte.
struct Response {
  ResponseHeader header{};
  std::array<std::byte, kMaxPayloadBytes> bytes{};
  std::size_t size = 0;
  constexpr std::span<const std::byte> payload() const {
    return std::span<const std::byte>(bytes.data(), size);
  }
};

enum class StreamEvent : std::uint8_t {
  kNothing = 0,  // inside a frame, an empty frame, or a bad one (counted)
  kTelemetry,    // telemetry() holds a sample record
  kResponse,     // response() holds a response (header.version may differ: check it)
};

struct StreamCounters {
  std::uint32_t telemetry_frames = 0;
  std::uint32_t responses = 0;
  std::uint32_t bad_cobs = 0;
  std::uint32_t bad_crc = 0;
  std::uint32_t bad_format = 0;  // CRC good: unknown type, bad length, bad telemetry fields
  std::uint32_t oversized = 0;
  std::uint32_t missing_records = 0;  // telemetry records missing between good frames
  std::uint32_t device_overflow = 0;  // the device's overflow count from the latest record
};

class StreamSplitter {
 public:
  static constexpr std::size_t kMaxFrameBytes = kMaxResponseFrameBytes > telemetry::kMaxPayloadBytes
                                                    ? kMaxResponseFrameBytes
                                                    : telemetry::kMaxPayloadBytes;

  constexpr StreamEvent feed(std::byte b) {
    switch (assembler_.feed(b)) {
      case Assembly::kPending:
      case Assembly::kEmpty:
        return StreamEvent::kNothing;
      case Assembly::kOversized:
        ++counters_.oversized;
        return StreamEvent::kNothing;
      case Assembly::kBadCobs:
        ++counters_.bad_cobs;
        return StreamEvent::kNothing;
      case Assembly::kFrame:
        break;
    }
    const std::span<const std::byte> frame = assembler_.frame();
    if (!frame.empty() && static_cast<std::uint8_t>(frame[0]) == kFrameTypeTelemetry) {
      return take_telemetry(frame);
    }
    return take_response(frame);
  }

  // Feeds a chunk: on_telemetry(const telemetry::DecodedFrame&) and
  // on_response(const Response&) for every frame in it, in stream order.
  template <class OnTelemetry, class OnResponse>
  constexpr void feed(std::span<const std::byte> bytes, OnTelemetry&& on_telemetry,
                      OnResponse&& on_response) {
    for (const std::byte b : bytes) {
      const StreamEvent event = feed(b);
      if (event == StreamEvent::kTelemetry) on_telemetry(telemetry_);
      if (event == StreamEvent::kResponse) on_response(response_);
    }
  }

  const telemetry::DecodedFrame& telemetry() const { return telemetry_; }
  const Response& response() const { return response_; }
  const StreamCounters& counters() const { return counters_; }

 private:
  constexpr StreamEvent take_telemetry(std::span<const std::byte> frame) {
    bool crc_failed = false;
    telemetry::DecodedFrame decoded;
    if (!telemetry::parse_payload(frame, decoded, crc_failed)) {
      ++(crc_failed ? counters_.bad_crc : counters_.bad_format);
      return StreamEvent::kNothing;
    }
    if (counters_.telemetry_frames != 0 && decoded.decimation == telemetry_.decimation) {
      // As telemetry::FrameDecoder counts them: records are `decimation` samples apart.
      const std::uint32_t gap = decoded.sample_index - telemetry_.sample_index;
      if (gap > decoded.decimation) counters_.missing_records += gap / decoded.decimation - 1U;
    }
    telemetry_ = decoded;
    counters_.device_overflow = decoded.overflow_count;
    ++counters_.telemetry_frames;
    return StreamEvent::kTelemetry;
  }

  constexpr StreamEvent take_response(std::span<const std::byte> frame) {
    const ParsedResponse parsed = parse_response(frame);
    switch (parsed.error) {
      case FrameError::kNone:
      case FrameError::kBadVersion:  // another version's answer: its header is readable
        break;
      case FrameError::kTooShort:
      case FrameError::kBadCrc:
        ++counters_.bad_crc;
        return StreamEvent::kNothing;
      default:
        ++counters_.bad_format;
        return StreamEvent::kNothing;
    }
    response_.header = parsed.header;
    response_.size = parsed.payload.size();
    for (std::size_t i = 0; i < response_.size; ++i) response_.bytes[i] = parsed.payload[i];
    ++counters_.responses;
    return StreamEvent::kResponse;
  }

  FrameAssembler<kMaxFrameBytes> assembler_{};
  telemetry::DecodedFrame telemetry_{};
  Response response_{};
  StreamCounters counters_{};
};

}  // namespace nanoservo::link
