#pragma once
// IEEE-754 binary32 classification from the bit pattern. Independent of -ffast-math and of
// libm, so the same checks hold on the host and on both MCUs.
#include <bit>
#include <cstdint>

namespace nanoservo {

constexpr bool is_finite(float value) {
  return (std::bit_cast<std::uint32_t>(value) & 0x7F800000U) != 0x7F800000U;
}

// True for a subnormal: exponent field 0, fraction not 0. Flush-to-zero targets (the FPU cores
// and the host, hal/float_environment.hpp) read such an operand as 0, soft-float cores do not,
// so a stored subnormal would not mean the same number everywhere.
constexpr bool is_subnormal(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  return (bits & 0x7F800000U) == 0U && (bits & 0x007FFFFFU) != 0U;
}

// True for +2^k, k any normal exponent (the Q31 full scales must be powers of two).
constexpr bool is_positive_power_of_two(float value) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(value);
  const std::uint32_t exponent = (bits >> 23U) & 0xFFU;
  return (bits & 0x807FFFFFU) == 0U && exponent != 0U && exponent != 0xFFU;
}

}  // namespace nanoservo
