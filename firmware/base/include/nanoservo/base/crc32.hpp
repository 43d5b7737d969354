#pragma once
// CRC-32 (IEEE 802.3, the zlib/PNG CRC): reflected polynomial 0xEDB88320, initial value
// 0xFFFFFFFF, final XOR 0xFFFFFFFF. Check value: crc32("123456789") = 0xCBF43926.
// Table-driven, one byte per step; the table is built at compile time so host and target
// carry the same constants without a generated file.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace nanoservo {

inline constexpr std::uint32_t kCrc32Polynomial = 0xEDB88320U;

namespace detail {
constexpr std::array<std::uint32_t, 256> make_crc32_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t byte = 0; byte < 256U; ++byte) {
    std::uint32_t crc = byte;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 1U) != 0U ? (crc >> 1U) ^ kCrc32Polynomial : crc >> 1U;
    }
    table[byte] = crc;
  }
  return table;
}
inline constexpr std::array<std::uint32_t, 256> kCrc32Table = make_crc32_table();
}  // namespace detail

// Incremental form: start from kCrc32Init, feed chunks with crc32_update, finish with
// crc32_finish. crc32() does all three for one contiguous buffer.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFU;

constexpr std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> bytes) {
  for (const std::byte b : bytes) {
    const auto index = static_cast<std::uint8_t>(state ^ static_cast<std::uint32_t>(b));
    state = (state >> 8U) ^ detail::kCrc32Table[index];
  }
  return state;
}

constexpr std::uint32_t crc32_finish(std::uint32_t state) {
  return state ^ 0xFFFFFFFFU;
}

constexpr std::uint32_t crc32(std::span<const std::byte> bytes) {
  return crc32_finish(crc32_update(kCrc32Init, bytes));
}

}  // namespace nanoservo
