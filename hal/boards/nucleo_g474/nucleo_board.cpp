// NUCLEO-G474RE bring-up and the board hooks (console over the VCP, fault latch).
#include "nucleo_board.hpp"

#include <cstddef>
#include <span>

#include "board_hooks.hpp"

namespace nanoservo::board::nucleo_g474 {

namespace {
Board the_board;

// >= 1 µs at up to 170 MHz: 200 iterations of at least one cycle each (RM0440 §6.1.5 wait
// between the SYSCLK switch and AHB /1).
void delay_1us() {
  for (int i = 0; i < 200; ++i) __asm__ volatile("nop");
}
}  // namespace

Board& board() {
  return the_board;
}

void Board::init() {
  g4::configure_sysclk_170mhz<Bus>(delay_1us);
  hal::modify<Bus>(g4::rcc::kAhb1Enr, 0U, g4::rcc::kAhb1Dma1En | g4::rcc::kAhb1DmaMux1En);
  hal::modify<Bus>(g4::rcc::kAhb2Enr, 0U, g4::rcc::kAhb2GpioAEn | g4::rcc::kAhb2GpioBEn);
  hal::modify<Bus>(
      g4::rcc::kApb1Enr1, 0U,
      g4::rcc::kApb1Tim2En | g4::rcc::kApb1Tim6En | g4::rcc::kApb1Spi2En | g4::rcc::kApb1Usart2En);
  static_cast<void>(Bus::read(g4::rcc::kApb1Enr1));

  fault_led_.set(false);
  FaultLed::configure(g4::PinMode::kOutput);
  timing_pin_.set(false);
  TimingPin::configure(g4::PinMode::kOutput, g4::PinSpeed::kVeryHigh);

  EncoderA::configure_alternate(1);
  EncoderB::configure_alternate(1);
  EncoderIndex::configure_alternate(14);
  EncoderError::configure(g4::PinMode::kInput);
  Encoder::init();

  DacSync{}.set(true);
  DacSync::configure(g4::PinMode::kOutput, g4::PinSpeed::kVeryHigh);
  DacLdac{}.set(true);
  DacLdac::configure(g4::PinMode::kOutput, g4::PinSpeed::kVeryHigh);
  DacSck::configure_alternate(5);
  DacMosi::configure_alternate(5);
  dac_.init(kDacSafeCode);

  VcpTx::configure_alternate(7, g4::PinSpeed::kMedium);
  VcpRx::configure_alternate(7, g4::PinSpeed::kMedium);
  link_.init<g4::kSysclkHz, kLinkBaud>();  // USART2 on PCLK1 = SYSCLK (APB1 /1)

  Cycles::enable();
}

}  // namespace nanoservo::board::nucleo_g474

namespace nanoservo::board {

void early_init() {
  nucleo_g474::board().init();
}

// The common startup's text hook. The NUCLEO image itself prints nothing: USART2 carries only the
// link's frames (main.cpp), and text would reach the host as a bad frame.
void console_write(const char* text, std::size_t length) {
  nucleo_g474::board().telemetry().write(std::as_bytes(std::span<const char>(text, length)));
}

void exit(int) {
  for (;;) {
    nucleo_g474::board().telemetry().service();
  }
}

// Latch: output to the safe code, LED on, stop. The DAC write is a plain register sequence,
// valid in any fault context because the SPI was set up before the tick could run.
void fault(const char*) {
  auto& b = nucleo_g474::board();
  b.fault_led().set(true);
  b.dac().write(nucleo_g474::kDacSafeCode);
  b.dac().latch();
  for (;;) {
  }
}

}  // namespace nanoservo::board
