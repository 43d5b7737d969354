#pragma once
// Consistent Overhead Byte Stuffing (Cheshire & Baker, 1999). encode() removes every 0x00 from
// a frame so that a single 0x00 can delimit frames on a byte stream; a receiver that joins
// mid-stream or loses bytes resynchronizes at the next 0x00. Overhead: one byte per started
// block of 254 bytes, i.e. encoded size ≤ n + ⌊n/254⌋ + 1, plus the delimiter.
#include <cstddef>
#include <cstdint>
#include <span>

namespace nanoservo::telemetry::cobs {

constexpr std::size_t max_encoded_size(std::size_t n) {
  return n + n / 254 + 1;
}

// Encodes `in` into `out` (no delimiter). Returns the encoded size, or 0 if `out` is too small.
constexpr std::size_t encode(std::span<const std::byte> in, std::span<std::byte> out) {
  if (out.size() < max_encoded_size(in.size())) return 0;
  std::size_t code_index = 0;
  std::size_t write = 1;
  std::uint8_t code = 1;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const std::byte b = in[i];
    if (b == std::byte{0}) {
      out[code_index] = static_cast<std::byte>(code);
      code_index = write++;
      code = 1;
      continue;
    }
    out[write++] = b;
    ++code;
    // A full block of 254 data bytes ends without an implied zero; a new block starts only if
    // more data follows (the canonical encoding: 254 non-zero bytes encode as FF + data).
    if (code == 0xFF && i + 1 < in.size()) {
      out[code_index] = static_cast<std::byte>(code);
      code_index = write++;
      code = 1;
    }
  }
  out[code_index] = static_cast<std::byte>(code);
  return write;
}

// Decodes one frame (without its delimiter) into `out`. Returns the decoded size, or -1 if the
// input contains a 0x00, a code byte points past the end, or `out` is too small.
[[nodiscard]] constexpr std::ptrdiff_t decode(std::span<const std::byte> in,
                                              std::span<std::byte> out) {
  std::size_t read = 0;
  std::size_t write = 0;
  while (read < in.size()) {
    const auto code = static_cast<std::uint8_t>(in[read++]);
    if (code == 0) return -1;
    const std::size_t run = code - 1U;
    if (run > in.size() - read || run > out.size() - write) return -1;
    for (std::size_t i = 0; i < run; ++i) {
      if (in[read] == std::byte{0}) return -1;
      out[write++] = in[read++];
    }
    if (code != 0xFF && read < in.size()) {
      if (write >= out.size()) return -1;
      out[write++] = std::byte{0};
    }
  }
  return static_cast<std::ptrdiff_t>(write);
}

}  // namespace nanoservo::telemetry::cobs
