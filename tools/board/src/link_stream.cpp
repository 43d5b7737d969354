#include "nanoservo/board/link_stream.hpp"

#include <array>

#include "nanoservo/telemetry/cobs.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::board {

void LinkStream::feed(std::span<const std::byte> bytes) {
  for (const std::byte b : bytes) {
    if (b != std::byte{0}) {
      if (frame_.size() < kMaxLinkFrameBytes) {
        frame_.push_back(b);
      } else {
        overflowed_ = true;
      }
      continue;
    }
    finish_frame();
    frame_.clear();
    overflowed_ = false;
  }
}

void LinkStream::finish_frame() {
  if (overflowed_) {
    ++split_.oversized;
    return;
  }
  std::array<std::byte, kMaxLinkFrameBytes> payload{};
  const std::ptrdiff_t n = telemetry::cobs::decode(frame_, payload);
  const bool other_type =
      n > 0 && static_cast<std::uint8_t>(payload[0]) != telemetry::kFrameTypeSample;
  if (other_type) {
    ++split_.other_frames;
    if (on_other_)
      on_other_(std::span<const std::byte>(payload.data(), static_cast<std::size_t>(n)));
    return;
  }
  // Telemetry, and whatever could not be decoded: the firmware's decoder checks and counts it
  // by reason (bad COBS, CRC, format, an empty frame between two delimiters).
  for (const std::byte b : frame_) decoder_.feed(b);
  if (decoder_.feed(std::byte{0}) && on_telemetry_) on_telemetry_(decoder_.frame());
}

}  // namespace nanoservo::board
