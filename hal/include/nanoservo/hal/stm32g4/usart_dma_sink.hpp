#pragma once
// USART2 transmit through DMA1 channel 1 (TelemetrySink concept). The ST-LINK virtual COM port
// of the NUCLEO-G474RE is wired to USART2 (PA2 TX, PA3 RX).
//
// Two buffers: the control step appends to the one being filled while DMA sends the other;
// service() (called from write() and from the main loop) hands a filled buffer to the DMA as
// soon as the previous transfer is done. write() never waits: it accepts what fits and returns
// the count, so the telemetry layer can count what was dropped (never silent).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

namespace nanoservo::hal::stm32g4 {

// USART_BRR for kBaud from a kernel clock of kClockHz with 16x oversampling (OVER8 = 0), and
// whether the USART can send at that rate. UsartDmaSink::init refuses at compile time what this
// rejects; the predicates are public so that tests/hal/usart_dma_sink_test.cpp can show a
// rejected configuration.
template <std::uint32_t kClockHz, std::uint32_t kBaud>
struct UsartBaud {
  // BRR = USARTDIV = clock / baud, rounded to the nearest integer.
  static constexpr std::uint64_t kBrr =
      kBaud == 0 ? 0 : (std::uint64_t{kClockHz} + kBaud / 2) / kBaud;
  // With OVER8 = 0, USARTDIV must be at least 16 (RM0440, USART_BRR); BRR has 16 bits.
  static constexpr bool kBrrInRange = kBrr >= 16 && kBrr <= 0xFFFF;
  // The receiver samples each bit near its centre, timed from the falling edge of the start bit,
  // so the bit timings of sender and receiver may drift apart by less than half a bit over the
  // frame's 10 bits less the sampling uncertainty: RM0440 ("Tolerance of the USART receiver to
  // clock deviation") gives 3.33 % for 8 data bits, 16x oversampling, 3-sample majority
  // (ONEBIT = 0) and BRR[3:0] != 0 (3.75 % with BRR[3:0] = 0), for the sum of every deviation.
  // This side contributes the BRR's rounding and its clock's error (HSI16, clock.hpp: about
  // ±1 % over temperature); the receiver (the ST-LINK's virtual COM port) its own rounding and
  // clock. Holding the rounding to ±1 % keeps this side at ±2 % and leaves 1.33 % for the
  // receiver. The sent rate is clock / BRR, so the relative error is |clock - baud * BRR| /
  // (baud * BRR).
  static constexpr std::uint64_t kExactClockHz = std::uint64_t{kBaud} * kBrr;
  static constexpr std::uint64_t kRoundingErrorHz =
      kExactClockHz > kClockHz ? kExactClockHz - kClockHz : kClockHz - kExactClockHz;
  static constexpr bool kBaudWithinTolerance =
      kBrr != 0 && kRoundingErrorHz * 100U <= kExactClockHz;
  static constexpr bool kValid = kBrrInRange && kBaudWithinTolerance;
  static constexpr std::uint32_t kBrrValue = static_cast<std::uint32_t>(kBrr);
};

template <RegisterBus Bus, std::uintptr_t kUsart, std::uintptr_t kDma, unsigned kChannel,
          std::uint32_t kRequest, std::size_t kBufferBytes = 512>
class UsartDmaSink {
 public:
  static constexpr std::uintptr_t kChannelBase = dma::channel_base(kDma, kChannel);

  // kUsartClockHz: the USART's kernel clock (PCLK1 for USART2 at reset); kBaud: the line rate.
  template <std::uint32_t kUsartClockHz, std::uint32_t kBaud>
  void init() {
    using Baud = UsartBaud<kUsartClockHz, kBaud>;
    static_assert(Baud::kBrrInRange,
                  "USART: BRR = clock / baud must lie in [16, 65535] with 16x oversampling");
    static_assert(Baud::kBaudWithinTolerance,
                  "USART: the baud rate this clock gives is more than 1 % off the one asked for");
    Bus::write(kUsart + usart::kCr1, 0U);
    Bus::write(kUsart + usart::kBrr, Baud::kBrrValue);  // 16x oversampling
    Bus::write(kUsart + usart::kCr3, usart::kCr3Dmat);
    Bus::write(kUsart + usart::kCr1, usart::kCr1Ue | usart::kCr1Te);
    Bus::write(dmamux::channel_config(kChannel), kRequest);
    Bus::write(kChannelBase + dma::kCcr, 0U);
    Bus::write(kChannelBase + dma::kCpar, address_of_tdr());
  }

  std::size_t write(std::span<const std::byte> bytes) {
    std::size_t accepted = 0;
    auto& buffer = buffers_[filling_];
    while (accepted < bytes.size() && fill_ < kBufferBytes) buffer[fill_++] = bytes[accepted++];
    service();
    return accepted;
  }

  void service() {
    if (fill_ == 0U || !dma_idle()) return;
    Bus::write(kChannelBase + dma::kCcr, 0U);
    Bus::write(kDma + dma::kIfcr, dma::clear_all_flags(kChannel));
    Bus::write(kChannelBase + dma::kCmar, address_of(buffers_[filling_].data()));
    Bus::write(kChannelBase + dma::kCndtr, static_cast<std::uint32_t>(fill_));
    Bus::write(kChannelBase + dma::kCcr,
               dma::kCcrDirMemoryToPeripheral | dma::kCcrMinc | dma::kCcrPriorityLow | dma::kCcrEn);
    filling_ ^= 1U;
    fill_ = 0;
  }

  bool dma_idle() const {
    return (Bus::read(kChannelBase + dma::kCcr) & dma::kCcrEn) == 0U ||
           Bus::read(kChannelBase + dma::kCndtr) == 0U;
  }

  const std::byte* buffer(unsigned index) const { return buffers_[index].data(); }

 private:
  static std::uint32_t address_of_tdr() { return static_cast<std::uint32_t>(kUsart + usart::kTdr); }
  // The DMA sees 32-bit addresses; on the host (tests) only the low bits are recorded.
  static std::uint32_t address_of(const std::byte* pointer) {
    return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(pointer));
  }

  std::array<std::array<std::byte, kBufferBytes>, 2> buffers_{};
  unsigned filling_ = 0;
  std::size_t fill_ = 0;
};

}  // namespace nanoservo::hal::stm32g4
