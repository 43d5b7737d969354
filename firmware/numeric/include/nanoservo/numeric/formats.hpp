#pragma once
// Numeric formats of the control arithmetic, selected at compile time as a policy type.
#include <concepts>
#include <cstdint>

namespace nanoservo {

// float32 throughout. Signals are in physical units: positions in micrometres, voltages in volts.
struct F32 {
  using Sample = float;
  static constexpr const char* kName = "f32";
};

// Q31 fixed point. Signals are int32 fractions of a per-signal full scale (see
// ControllerScaling); accumulators are 64-bit; recursive state is 64-bit.
struct Q31 {
  using Sample = std::int32_t;
  static constexpr const char* kName = "q31";
};

template <class T>
concept NumericFormat = std::same_as<T, F32> || std::same_as<T, Q31>;

}  // namespace nanoservo
