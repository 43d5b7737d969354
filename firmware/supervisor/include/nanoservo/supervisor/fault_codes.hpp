#pragma once
// Fault reason codes of the servo supervisor. The numeric values are part of the telemetry frame
// (telemetry/README.md) and the host decoder: append only, never renumber.
#include <cstdint>

namespace nanoservo::supervisor {

enum class FaultCode : std::uint8_t {
  kNone = 0,
  kNonFinite = 1,              // float build: NaN/inf in the controller or its DAC command
  kAccumulatorSaturation = 2,  // Q31 build: kernel saturations since arming above threshold
  kEncoderJump = 3,            // |Δcount| between two samples above the configured step
  kEncoderSignalLost = 4,      // encoder reports loss of signal / error input
  kTravelLimit = 5,            // position outside [travel_min, travel_max]
  kDeadlineOverrun = 6,        // the HAL tick reported an overrun
  kBadCoefficientBlob = 7,     // a coefficient blob failed validation (previous set kept)
};

inline constexpr std::uint8_t kFaultCodeCount = 8;

// One bit per code in the supervisor's 16-bit fault mask (and the telemetry's).
static_assert(kFaultCodeCount <= 16, "fault_bit() needs a wider mask");
constexpr std::uint16_t fault_bit(FaultCode code) {
  return static_cast<std::uint16_t>(1U << static_cast<unsigned>(code));
}

constexpr const char* to_string(FaultCode code) {
  switch (code) {
    case FaultCode::kNone:
      return "none";
    case FaultCode::kNonFinite:
      return "non-finite value";
    case FaultCode::kAccumulatorSaturation:
      return "Q31 accumulator saturation";
    case FaultCode::kEncoderJump:
      return "encoder jump";
    case FaultCode::kEncoderSignalLost:
      return "encoder signal lost";
    case FaultCode::kTravelLimit:
      return "position outside travel limits";
    case FaultCode::kDeadlineOverrun:
      return "deadline overrun";
    case FaultCode::kBadCoefficientBlob:
      return "bad coefficient blob";
  }
  return "unknown";
}

}  // namespace nanoservo::supervisor
