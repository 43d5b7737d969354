#pragma once
// CRC-32 of a fixed reference-generator sequence (sine with start and stop ramps), evaluable at
// compile time and at run time, for the determinism checks on the host and the MCU compilers.
#include <array>
#include <bit>
#include <cstdint>

#include "nanoservo/base/crc32.hpp"
#include "nanoservo/reference/reference_generator.hpp"

namespace nanoservo::test {

using reference::ReferenceConfig;
using reference::ReferenceGenerator;
using reference::ReferenceStatus;
using reference::Waveform;

// The CRCs the host computes (ReferenceDeterminism test) for 1500 samples.
inline constexpr std::uint32_t kReferenceCrcF32 = 0x686c6aa1U;
inline constexpr std::uint32_t kReferenceCrcQ31 = 0xb9b624fdU;

template <class Format>
constexpr std::uint32_t reference_crc(std::uint32_t samples) {
  ReferenceConfig c;
  c.waveform = Waveform::kSine;
  c.amplitude_um = 45.0F;
  c.offset_um = 50.0F;
  c.rest_um = 3.0F;
  c.frequency_hz = 49.74F;
  c.phase_rad = 0.25F;
  c.ramp_samples = 300;
  ReferenceGenerator<Format> gen;
  if (gen.configure(c) != ReferenceStatus::kOk) return 0;
  gen.start();
  std::uint32_t crc = nanoservo::kCrc32Init;
  for (std::uint32_t n = 0; n < samples; ++n) {
    if (n == samples - 200) gen.stop();
    const auto bits = std::bit_cast<std::uint32_t>(gen.next());
    const std::array<std::byte, 4> b{std::byte(bits & 0xFF), std::byte((bits >> 8) & 0xFF),
                                     std::byte((bits >> 16) & 0xFF), std::byte(bits >> 24)};
    crc = nanoservo::crc32_update(crc, b);
  }
  return nanoservo::crc32_finish(crc);
}

}  // namespace nanoservo::test
