#pragma once
// Little-endian field codecs over bounded byte buffers. Serialized formats (coefficient blob,
// telemetry frames) are written field by field through these, never by copying structs, so the
// byte layout does not depend on the compiler's padding or the host's endianness.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace nanoservo {

// Appends fields to a fixed buffer. A write that does not fit sets overflowed() and writes
// nothing further; callers check once at the end instead of after every field.
class ByteWriter {
 public:
  explicit constexpr ByteWriter(std::span<std::byte> out) : out_(out) {}

  constexpr void u8(std::uint8_t value) { put(value, 1); }
  constexpr void u16(std::uint16_t value) { put(value, 2); }
  constexpr void u32(std::uint32_t value) { put(value, 4); }
  constexpr void i8(std::int8_t value) { u8(static_cast<std::uint8_t>(value)); }
  constexpr void i32(std::int32_t value) { u32(static_cast<std::uint32_t>(value)); }
  constexpr void f32(float value) { u32(std::bit_cast<std::uint32_t>(value)); }

  // Overwrites 4 bytes already written at `offset` (used for length and CRC fields).
  constexpr void patch_u32(std::size_t offset, std::uint32_t value) {
    if (offset + 4 > size_) {
      overflowed_ = true;
      return;
    }
    for (std::size_t i = 0; i < 4; ++i) {
      out_[offset + i] = static_cast<std::byte>((value >> (8U * i)) & 0xFFU);
    }
  }

  constexpr std::size_t size() const { return size_; }
  constexpr bool overflowed() const { return overflowed_; }
  constexpr std::span<const std::byte> written() const { return out_.first(size_); }

 private:
  constexpr void put(std::uint32_t value, std::size_t bytes) {
    if (overflowed_ || bytes > out_.size() - size_) {
      overflowed_ = true;
      return;
    }
    for (std::size_t i = 0; i < bytes; ++i) {
      out_[size_ + i] = static_cast<std::byte>((value >> (8U * i)) & 0xFFU);
    }
    size_ += bytes;
  }

  std::span<std::byte> out_;
  std::size_t size_ = 0;
  bool overflowed_ = false;
};

// Reads fields from a bounded buffer. A read past the end sets truncated() and returns 0;
// it never touches memory outside the span.
class ByteReader {
 public:
  explicit constexpr ByteReader(std::span<const std::byte> in) : in_(in) {}

  constexpr std::uint8_t u8() { return static_cast<std::uint8_t>(get(1)); }
  constexpr std::uint16_t u16() { return static_cast<std::uint16_t>(get(2)); }
  constexpr std::uint32_t u32() { return get(4); }
  constexpr std::int8_t i8() { return static_cast<std::int8_t>(u8()); }
  constexpr std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  constexpr float f32() { return std::bit_cast<float>(u32()); }

  constexpr std::size_t offset() const { return offset_; }
  constexpr std::size_t remaining() const { return in_.size() - offset_; }
  constexpr bool truncated() const { return truncated_; }

 private:
  constexpr std::uint32_t get(std::size_t bytes) {
    if (truncated_ || bytes > in_.size() - offset_) {
      truncated_ = true;
      return 0;
    }
    std::uint32_t value = 0;
    for (std::size_t i = 0; i < bytes; ++i) {
      value |= static_cast<std::uint32_t>(in_[offset_ + i]) << (8U * i);
    }
    offset_ += bytes;
    return value;
  }

  std::span<const std::byte> in_;
  std::size_t offset_ = 0;
  bool truncated_ = false;
};

}  // namespace nanoservo
