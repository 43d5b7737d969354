#pragma once
// The device's byte stream split by frame type (the board link's one stream, both directions:
// COBS frames, each ended by 0x00, the payload's first byte its type). Telemetry sample records
// (type 0x01) go to the firmware's telemetry FrameDecoder, which CRC-checks them and counts the
// records missing between good frames; every other frame the device sends (responses, 0x03)
// is handed, COBS-decoded but otherwise as received, to the command layer's callback, since
// responses and telemetry interleave on the same stream.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "nanoservo/telemetry/frame_decoder.hpp"

namespace nanoservo::board {

// The largest frame the splitter holds before its delimiter (encoded): a response carries at
// most a blob chunk and its header, well under this.
inline constexpr std::size_t kMaxLinkFrameBytes = 4096;

struct SplitStats {
  std::uint64_t other_frames = 0;  // frames of another type handed to the callback
  std::uint64_t oversized = 0;     // longer than kMaxLinkFrameBytes before a delimiter
};

class LinkStream {
 public:
  using OnTelemetry = std::function<void(const telemetry::DecodedFrame&)>;
  // The COBS-decoded payload of a frame of another type (its type byte first, CRC last).
  using OnOtherFrame = std::function<void(std::span<const std::byte>)>;

  LinkStream(OnTelemetry on_telemetry, OnOtherFrame on_other)
      : on_telemetry_(std::move(on_telemetry)), on_other_(std::move(on_other)) {}

  void feed(std::span<const std::byte> bytes);

  // A session hands the one stream to a capture and back (board_session.hpp).
  void set_on_telemetry(OnTelemetry f) { on_telemetry_ = std::move(f); }
  void set_on_other_frame(OnOtherFrame f) { on_other_ = std::move(f); }

  [[nodiscard]] const telemetry::DecoderStats& telemetry_stats() const { return decoder_.stats(); }
  [[nodiscard]] const SplitStats& split_stats() const { return split_; }

 private:
  void finish_frame();

  OnTelemetry on_telemetry_;
  OnOtherFrame on_other_;
  telemetry::FrameDecoder decoder_;
  std::vector<std::byte> frame_;
  bool overflowed_ = false;
  SplitStats split_{};
};

}  // namespace nanoservo::board
