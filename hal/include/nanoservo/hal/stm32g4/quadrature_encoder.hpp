#pragma once
// TIM2 as a 32-bit quadrature decoder for the linear encoder (RM0440 §29.3.22 encoder
// interface, §29.3.24 index): A on TI1, B on TI2, counting every edge of both (x4); the index
// pulse on ETR resets the count to 0 at the reference mark; the encoder's error output (RS-422
// receiver fault / signal-lost line, active low) on a GPIO input. The counter runs freely over
// the full 32 bits and wraps modulo 2^32; positions are differences of counts taken in the
// same modulo arithmetic (count_delta), so a wrap is invisible to the controller.
#include <cstdint>

#include "nanoservo/app/board.hpp"
#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

namespace nanoservo::hal::stm32g4 {

// Signed distance from `previous` to `current` counts, exact while |motion| < 2^31 counts
// between two reads (at 1.2 nm per count: 2.5 m).
constexpr std::int32_t count_delta(std::uint32_t previous, std::uint32_t current) {
  const std::uint32_t difference = current - previous;  // modulo 2^32
  return difference < 0x8000'0000U ? static_cast<std::int32_t>(difference)
                                   : -static_cast<std::int32_t>(~difference) - 1;
}

// Two's-complement view of a modulo-2^32 count, without implementation-defined conversion.
constexpr std::int32_t to_signed_count(std::uint32_t count) {
  return count_delta(0U, count);
}

template <RegisterBus Bus, std::uintptr_t kTimer, class ErrorInput>
class QuadratureEncoder {
 public:
  // Digital filter on A, B and index: N=8 samples at f_DTS/... (IC1F = 0011: f_CK_INT, N = 8),
  // which rejects glitches shorter than 8 / 170 MHz = 47 ns while passing a 1.2 nm / count
  // encoder at up to several m/s.
  static constexpr std::uint32_t kInputFilter = 0x3U;

  static void init() {
    Bus::write(kTimer + tim::kCr1, 0U);
    Bus::write(kTimer + tim::kCcmr1, tim::kCcmr1Cc1sTi1 | tim::kCcmr1Cc2sTi2 |
                                         (kInputFilter << tim::kCcmr1Ic1fShift) |
                                         (kInputFilter << tim::kCcmr1Ic2fShift));
    Bus::write(kTimer + tim::kCcer, 0U);  // non-inverted A and B
    Bus::write(kTimer + tim::kSmcr, tim::kSmcrSmsEncoderX4 | (kInputFilter << tim::kSmcrEtfShift));
    Bus::write(kTimer + tim::kAf1, 0U);  // ETRSEL = 0000: ETR pin (index)
    Bus::write(kTimer + tim::kEcr,
               tim::kEcrIndexEnable | tim::kEcrIndexBothDirections | tim::kEcrIndexPositionAll);
    Bus::write(kTimer + tim::kArr, 0xFFFF'FFFFU);  // full 32-bit range
    Bus::write(kTimer + tim::kCnt, 0U);
    Bus::write(kTimer + tim::kSr, 0U);
    Bus::write(kTimer + tim::kCr1, tim::kCr1Cen);
  }

  // Index and error flags are sticky in SR until read here (rc_w0: write 0 to clear).
  app::EncoderSample read() {
    const std::uint32_t count = Bus::read(kTimer + tim::kCnt);
    const std::uint32_t status = Bus::read(kTimer + tim::kSr);
    const std::uint32_t seen = status & (tim::kSrIdxf | tim::kSrTerrf | tim::kSrIerrf);
    if (seen != 0U) Bus::write(kTimer + tim::kSr, ~seen);
    app::EncoderSample sample;
    sample.count = to_signed_count(count);
    sample.index_seen = (seen & tim::kSrIdxf) != 0U;
    // A transition error (both channels changed at once) means counts were lost.
    sample.signal_ok = ErrorInput::read() && (seen & tim::kSrTerrf) == 0U;
    return sample;
  }
};

}  // namespace nanoservo::hal::stm32g4
