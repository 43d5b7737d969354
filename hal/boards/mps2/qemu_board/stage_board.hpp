#pragma once
// The QEMU board image's board: the simulated stage of the processor-in-the-loop run
// (sim::SimBoard: the plant, its DAC and encoder, stepped as `nanoservo sim` steps them) behind
// the firmware, with the MPS2's real SysTick as the 20 kHz control tick (its overrun count is
// the supervisor's, as on the NUCLEO) and UART0 as the command link.
//
// One tick (the SysTick handler, qemu_board_main.cpp): stage().begin_tick(), ServoApp::on_tick(),
// stage().end_tick(), the lockstep order of sim_board.hpp. Telemetry leaves through the link
// runtime, which frames onto link(); telemetry() (the stage's counting sink) stays unused.
#include <cstddef>
#include <cstdint>
#include <span>

#include "mps2_board.hpp"
#include "nanoservo/app/board.hpp"
#include "nanoservo/hal/cmsdk/uart.hpp"
#include "nanoservo/hal/cortex_m/systick_tick.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/sim/sim_board.hpp"

namespace nanoservo::board::mps2 {

// UART0 as the link port (app::LinkPort): both directions non-blocking.
class LinkUart {
 public:
  using Uart = hal::cmsdk::Uart<hal::MmioBus, kUart0Base>;
  static void init(std::uint32_t baud) { Uart::init(kCoreClockHz, baud, true); }
  std::size_t read(std::span<std::byte> into) { return Uart::read(into); }
  std::size_t write(std::span<const std::byte> bytes) { return Uart::write_some(bytes); }
};
static_assert(app::LinkPort<LinkUart>);

class StageBoard {
 public:
  using Tick = hal::cortex_m::SysTickControlTick<hal::MmioBus>;

  // The float environment is the start-up code's (hal::kFirmwareUnderflow is ignored on the MCU,
  // sim_board.hpp).
  StageBoard(const sim::PlantSetup& plant, sim::DacLatch latch)
      : stage_(plant, false, hal::kFirmwareUnderflow, latch) {}

  sim::SimDac& dac() { return stage_.dac(); }
  sim::SimEncoder& encoder() { return stage_.encoder(); }
  Tick& tick() { return tick_; }
  Tick& cycles() { return tick_; }
  sim::SimTelemetry& telemetry() { return stage_.telemetry(); }
  FpgaLed<0>& timing_pin() { return timing_pin_; }
  FpgaLed<1>& fault_led() { return fault_led_; }

  sim::SimBoard& stage() { return stage_; }
  LinkUart& link() { return link_; }

 private:
  sim::SimBoard stage_;
  Tick tick_;
  LinkUart link_;
  FpgaLed<0> timing_pin_;
  FpgaLed<1> fault_led_;
};
static_assert(app::ServoBoard<StageBoard>);

}  // namespace nanoservo::board::mps2
