#pragma once
// Minimal text output over the board console, without printf (which would pull in newlib's
// heap-using stdio). Where results are compared bit for bit the caller prints a float's bit
// pattern with print_hex; print_fixed writes decimal where a person reads them.
#include <cstdint>
#include <cstring>

#include "board_hooks.hpp"

namespace nanoservo::board {

inline void print(const char* text) {
  console_write(text, std::strlen(text));
}

inline void print_unsigned(std::uint64_t value) {
  char digits[21];
  std::size_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10U);
    value /= 10U;
  } while (value != 0U);
  char out[21];
  for (std::size_t i = 0; i < n; ++i) out[i] = digits[n - 1 - i];
  console_write(out, n);
}

inline void print_signed(std::int64_t value) {
  if (value < 0) {
    print("-");
    print_unsigned(static_cast<std::uint64_t>(-(value + 1)) + 1U);
  } else {
    print_unsigned(static_cast<std::uint64_t>(value));
  }
}

inline void print_hex(std::uint32_t value) {
  char out[8];
  for (int i = 7; i >= 0; --i) {
    const std::uint32_t nibble = value & 0xFU;
    out[i] = static_cast<char>(nibble < 10U ? '0' + nibble : 'a' + nibble - 10U);
    value >>= 4U;
  }
  console_write(out, 8);
}

// value with `decimals` fractional digits (|value| < 9.2e18 / 10^decimals).
inline void print_fixed(double value, unsigned decimals) {
  double scale = 1.0;
  for (unsigned i = 0; i < decimals; ++i) scale *= 10.0;
  const bool negative = value < 0.0;
  const auto scaled = static_cast<std::uint64_t>((negative ? -value : value) * scale + 0.5);
  const auto whole_scale = static_cast<std::uint64_t>(scale);
  if (negative) print("-");
  print_unsigned(scaled / whole_scale);
  if (decimals == 0U) return;
  print(".");
  std::uint64_t fraction = scaled % whole_scale;
  char out[20];
  for (unsigned i = decimals; i > 0U; --i) {
    out[i - 1U] = static_cast<char>('0' + fraction % 10U);
    fraction /= 10U;
  }
  console_write(out, decimals);
}

}  // namespace nanoservo::board
