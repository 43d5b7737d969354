#pragma once
// The QEMU MPS2 board (AN385 Cortex-M3 / AN386 Cortex-M4F) as a ServoBoard. It has no DAC and
// no encoder: in the processor-in-the-loop images the simulated stage runs on the target, and
// the DAC and encoder are its input and output registers (SimulatedDac / SimulatedEncoder).
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/app/board.hpp"
#include "nanoservo/hal/cmsdk/uart.hpp"
#include "nanoservo/hal/cortex_m/systick_tick.hpp"
#include "nanoservo/hal/register_bus.hpp"

namespace nanoservo::board::mps2 {

inline constexpr std::uint32_t kCoreClockHz = 25'000'000;  // QEMU mps2 system clock
inline constexpr std::uintptr_t kUart0Base = 0x4000'4000U;
inline constexpr std::uintptr_t kFpgaIoLed = 0x4002'8000U;  // FPGAIO LED0 register

using Console = hal::cmsdk::Uart<hal::MmioBus, kUart0Base>;

// A DAC whose latched code the on-target plant model reads.
class SimulatedDac {
 public:
  static constexpr unsigned kBits = 20;
  void write(std::uint32_t code) { pending_ = code; }
  void latch() { latched_ = pending_; }
  std::uint32_t latched_code() const { return latched_; }

 private:
  std::uint32_t pending_ = 0;
  std::uint32_t latched_ = 0;
};

// An encoder whose count the on-target plant model sets.
class SimulatedEncoder {
 public:
  app::EncoderSample read() const { return sample_; }
  void set(app::EncoderSample sample) { sample_ = sample; }

 private:
  app::EncoderSample sample_{};
};

// FPGAIO user LEDs: LED0 is the timing pin, LED1 the fault LED.
template <unsigned kBit>
class FpgaLed {
 public:
  void set(bool level) {
    hal::modify<hal::MmioBus>(kFpgaIoLed, 1U << kBit, level ? 1U << kBit : 0U);
  }
  void toggle() { hal::MmioBus::write(kFpgaIoLed, hal::MmioBus::read(kFpgaIoLed) ^ (1U << kBit)); }
};

class Board {
 public:
  SimulatedDac& dac() { return dac_; }
  SimulatedEncoder& encoder() { return encoder_; }
  hal::cortex_m::SysTickControlTick<hal::MmioBus>& tick() { return tick_; }
  hal::cortex_m::SysTickControlTick<hal::MmioBus>& cycles() { return tick_; }
  Console& telemetry() { return console_; }
  FpgaLed<0>& timing_pin() { return timing_pin_; }
  FpgaLed<1>& fault_led() { return fault_led_; }

 private:
  SimulatedDac dac_;
  SimulatedEncoder encoder_;
  hal::cortex_m::SysTickControlTick<hal::MmioBus> tick_;
  Console console_;
  FpgaLed<0> timing_pin_;
  FpgaLed<1> fault_led_;
};
static_assert(app::ServoBoard<Board>);

}  // namespace nanoservo::board::mps2
