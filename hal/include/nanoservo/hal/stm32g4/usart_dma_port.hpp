#pragma once
// One USART as the board's command link (app::LinkPort): reception by DMA into a ring
// (UsartDmaReceiver), transmission by DMA from two buffers (UsartDmaSink). Both directions are
// non-blocking and used from the main loop only: the link runtime (firmware/link) writes its
// responses and the telemetry frames through write(), which accepts what fits and may take
// fewer bytes than offered; read() returns what arrived. read() also hands a filled transmit
// buffer to the DMA, so bytes accepted while the DMA was busy leave even when the runtime has
// nothing more to write.
#include <cstddef>
#include <cstdint>
#include <span>

namespace nanoservo::hal::stm32g4 {

template <class Transmitter, class Receiver>
class UsartDmaPort {
 public:
  // The USART is set up by the transmitter (baud rate, enable), then reception is added.
  template <std::uint32_t kUsartClockHz, std::uint32_t kBaud>
  void init() {
    transmitter_.template init<kUsartClockHz, kBaud>();
    receiver_.init();
  }

  std::size_t read(std::span<std::byte> into) {
    transmitter_.service();
    return receiver_.read(into);
  }
  std::size_t write(std::span<const std::byte> bytes) { return transmitter_.write(bytes); }

  Transmitter& transmitter() { return transmitter_; }
  Receiver& receiver() { return receiver_; }
  const Receiver& receiver() const { return receiver_; }

 private:
  Transmitter transmitter_;
  Receiver receiver_;
};

}  // namespace nanoservo::hal::stm32g4
