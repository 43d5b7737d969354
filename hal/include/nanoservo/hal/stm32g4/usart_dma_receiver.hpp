#pragma once
// USART reception by DMA into a circular ring (RM0440, "Reception using DMA"): the DMA channel
// copies every byte from USART_RDR into the ring and wraps at its end by itself (CIRC), so
// reception costs no interrupt at all and goes on while the main loop is busy (a flash save,
// firmware/store/README.md). read() runs in the main loop: it takes the DMA's write position
// from CNDTR and copies out what arrived since the last read.
//
// Nothing is lost silently:
//   - overrun (ORE: a byte arrived before the DMA had read the previous one out of RDR) and
//     the line errors (framing, noise, parity) are counted and cleared at each read. With
//     DDRE = 0 the DMA stays enabled after an error and the next good byte is transferred;
//   - a ring that the DMA overwrote before the reader took its bytes (the reader fell behind by
//     the whole ring) is counted as a ring overrun and the stale backlog is dropped, so the
//     reader resumes at the newest byte. The link's frame CRC rejects the frame that was cut
//     (firmware/link/README.md, "Frames").
//
// Detecting an overwritten ring: CNDTR gives the write position only modulo the ring size, so
// the DMA's half-transfer and transfer-complete flags (set when the write position reaches the
// middle and the start of the ring) tell whether it went further than the position alone says.
// A flag that the path from the last write position to the new one does not explain means at
// least one whole extra lap. This is exact whenever fewer than half a ring arrives between two
// reads beyond whole laps; otherwise an extra lap can hide behind a path that passes both
// points, and only the frame CRC sees the damage. UsartDmaReceiver tests in
// tests/hal/usart_dma_receiver_test.cpp.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

namespace nanoservo::hal::stm32g4 {

template <RegisterBus Bus, std::uintptr_t kUsart, std::uintptr_t kDma, unsigned kChannel,
          std::uint32_t kRequest, std::size_t kRingBytes = 2048>
class UsartDmaReceiver {
  static_assert(kRingBytes >= 4 && kRingBytes % 2 == 0 && kRingBytes <= 0xFFFF,
                "the ring must have an even size that CNDTR (16 bits) can count");

 public:
  static constexpr std::size_t kRing = kRingBytes;
  static constexpr std::uintptr_t kChannelBase = dma::channel_base(kDma, kChannel);
  static constexpr std::uint32_t kLineErrors = usart::kIsrPe | usart::kIsrFe | usart::kIsrNe;

  // After the USART's baud rate is set and it is enabled (UsartDmaSink::init): the channel is
  // programmed and enabled first, then DMAR and RE, so the first byte already has its channel.
  void init() {
    Bus::write(kChannelBase + dma::kCcr, 0U);
    Bus::write(kDma + dma::kIfcr, dma::clear_all_flags(kChannel));
    Bus::write(dmamux::channel_config(kChannel), kRequest);
    Bus::write(kChannelBase + dma::kCpar, static_cast<std::uint32_t>(kUsart + usart::kRdr));
    Bus::write(kChannelBase + dma::kCmar, address_of(ring_.data()));
    Bus::write(kChannelBase + dma::kCndtr, static_cast<std::uint32_t>(kRingBytes));
    // DIR = 0 (peripheral to memory), PSIZE = MSIZE = 8 bits.
    Bus::write(kChannelBase + dma::kCcr,
               dma::kCcrCirc | dma::kCcrMinc | dma::kCcrPriorityMedium | dma::kCcrEn);
    modify<Bus>(kUsart + usart::kCr3, 0U, usart::kCr3Dmar);
    Bus::write(kUsart + usart::kIcr, kLineErrors | usart::kIsrOre);
    modify<Bus>(kUsart + usart::kCr1, 0U, usart::kCr1Re);
    read_ = 0;
    last_write_ = 0;
  }

  // Non-blocking: the bytes received since the last call, at most into.size().
  std::size_t read(std::span<std::byte> into) {
    count_line_errors();
    const Snapshot now = snapshot();
    if (now.consistent && lost_bytes(now)) {
      ++ring_overruns_;
      read_ = now.write;
    }
    last_write_ = now.write;
    // The bytes the DMA wrote before CNDTR said so must be read after it, not hoisted above.
    std::atomic_signal_fence(std::memory_order_acquire);
    std::size_t n = 0;
    while (n < into.size() && read_ != now.write) {
      into[n++] = ring_[read_];
      read_ = read_ + 1 == kRingBytes ? 0 : read_ + 1;
    }
    return n;
  }

  std::uint32_t overruns() const { return overruns_; }
  std::uint32_t line_errors() const { return line_errors_; }
  std::uint32_t ring_overruns() const { return ring_overruns_; }
  const std::byte* ring() const { return ring_.data(); }
  std::byte* ring() { return ring_.data(); }

 private:
  static constexpr std::uint32_t kHalf = dma::half_transfer_flag(kChannel);
  static constexpr std::uint32_t kComplete = dma::transfer_complete_flag(kChannel);

  struct Snapshot {
    std::size_t write = 0;    // the DMA's next write index
    std::uint32_t laps = 0;   // the half and complete flags raised since the last read
    bool consistent = false;  // no byte arrived between the flags' read and the position's
  };

  static std::uint32_t address_of(const std::byte* pointer) {
    return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(pointer));
  }

  static std::size_t write_position() {
    const std::uint32_t remaining = Bus::read(kChannelBase + dma::kCndtr);
    if (remaining == 0U || remaining > kRingBytes) return 0;  // reloads to kRingBytes at once
    return kRingBytes - remaining;
  }

  void count_line_errors() {
    const std::uint32_t isr = Bus::read(kUsart + usart::kIsr);
    const std::uint32_t raised = isr & (kLineErrors | usart::kIsrOre);
    if (raised == 0U) return;
    if ((raised & usart::kIsrOre) != 0U) ++overruns_;
    if ((raised & kLineErrors) != 0U) ++line_errors_;
    Bus::write(kUsart + usart::kIcr, raised);
  }

  // The flags are read and cleared between two reads of the position; equal positions mean no
  // byte, hence no flag, arrived in between, so the flags belong exactly to the path up to it.
  // A byte takes 10 bit times (10.8 µs at 921 600 baud), so a retry is rare and three suffice.
  static Snapshot snapshot() {
    Snapshot s;
    for (int attempt = 0; attempt < 3 && !s.consistent; ++attempt) {
      const std::size_t before = write_position();
      const std::uint32_t seen = Bus::read(kDma + dma::kIsr) & (kHalf | kComplete);
      if (seen != 0U) Bus::write(kDma + dma::kIfcr, seen);
      s.laps |= seen;
      s.write = write_position();
      s.consistent = before == s.write;
    }
    return s;
  }

  // Steps from `from` forward until the write position first reaches `point` (1..kRingBytes).
  static std::size_t steps_to(std::size_t from, std::size_t point) {
    const std::size_t d = (point + kRingBytes - from) % kRingBytes;
    return d == 0 ? kRingBytes : d;
  }

  // true if the DMA overwrote bytes not yet read: an unexplained flag (a whole extra lap), or
  // arrivals that ran past the oldest unread byte.
  bool lost_bytes(const Snapshot& now) const {
    const std::size_t arrived = (now.write + kRingBytes - last_write_) % kRingBytes;
    const bool extra_lap =
        ((now.laps & kHalf) != 0U && steps_to(last_write_, kRingBytes / 2) > arrived) ||
        ((now.laps & kComplete) != 0U && steps_to(last_write_, 0) > arrived);
    const std::size_t backlog = (last_write_ + kRingBytes - read_) % kRingBytes;
    return extra_lap || backlog + arrived >= kRingBytes;
  }

  std::array<std::byte, kRingBytes> ring_{};
  std::size_t read_ = 0;        // the next byte to hand out
  std::size_t last_write_ = 0;  // the DMA's write position at the last read
  std::uint32_t overruns_ = 0;
  std::uint32_t line_errors_ = 0;
  std::uint32_t ring_overruns_ = 0;
};

}  // namespace nanoservo::hal::stm32g4
