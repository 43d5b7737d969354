#pragma once
// NUCLEO-G474RE as a ServoBoard (STM32G474RE, Cortex-M4F at 170 MHz). Pin map (UM2505 Arduino
// and morpho headers):
//   PA0  TIM2_CH1 (AF1)   encoder A           PA1  TIM2_CH2 (AF1)   encoder B
//   PA15 TIM2_ETR (AF14)  encoder index       PB4  input            encoder error, active low
//   PB13 SPI2_SCK (AF5)   AD5791 SCLK         PB15 SPI2_MOSI (AF5)  AD5791 SDIN
//   PB12 output           AD5791 SYNC         PB11 output           AD5791 LDAC
//   PA2  USART2_TX (AF7)  ST-LINK VCP         PA3  USART2_RX (AF7)  ST-LINK VCP
//   PA5  output           LD2, fault LED      PA10 output (D2)      timing pin for a scope
#include <cstdint>

#include "nanoservo/app/board.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/hal/cortex_m/dwt_cycle_counter.hpp"
#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/ad5791_spi.hpp"
#include "nanoservo/hal/stm32g4/clock.hpp"
#include "nanoservo/hal/stm32g4/control_tick.hpp"
#include "nanoservo/hal/stm32g4/gpio.hpp"
#include "nanoservo/hal/stm32g4/quadrature_encoder.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_port.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_receiver.hpp"
#include "nanoservo/hal/stm32g4/usart_dma_sink.hpp"

namespace nanoservo::board::nucleo_g474 {

using Bus = hal::MmioBus;
namespace g4 = hal::stm32g4;

using EncoderA = g4::GpioPin<Bus, g4::kGpioABase, 0>;
using EncoderB = g4::GpioPin<Bus, g4::kGpioABase, 1>;
using EncoderIndex = g4::GpioPin<Bus, g4::kGpioABase, 15>;
using EncoderError = g4::GpioPin<Bus, g4::kGpioBBase, 4>;
using DacSck = g4::GpioPin<Bus, g4::kGpioBBase, 13>;
using DacMosi = g4::GpioPin<Bus, g4::kGpioBBase, 15>;
using DacSync = g4::GpioPin<Bus, g4::kGpioBBase, 12>;
using DacLdac = g4::GpioPin<Bus, g4::kGpioBBase, 11>;
using VcpTx = g4::GpioPin<Bus, g4::kGpioABase, 2>;
using VcpRx = g4::GpioPin<Bus, g4::kGpioABase, 3>;
using FaultLed = g4::GpioPin<Bus, g4::kGpioABase, 5>;
using TimingPin = g4::GpioPin<Bus, g4::kGpioABase, 10>;

using Dac = g4::Ad5791Spi<Bus, g4::kSpi2Base, DacSync, DacLdac>;
using Encoder = g4::QuadratureEncoder<Bus, g4::kTim2Base, EncoderError>;
using Tick = g4::BasicTimerTick<Bus, g4::kTim6Base>;
using Cycles = hal::cortex_m::DwtCycleCounter<Bus>;
// The command link on the ST-LINK virtual COM port (USART2): transmit on DMA1 channel 1, receive
// on DMA1 channel 2 into a 2 KB ring, 22 ms of continuous input at the link rate.
using Telemetry =
    g4::UsartDmaSink<Bus, g4::kUsart2Base, g4::kDma1Base, 1, g4::dmamux::kRequestUsart2Tx>;
using LinkReceiver =
    g4::UsartDmaReceiver<Bus, g4::kUsart2Base, g4::kDma1Base, 2, g4::dmamux::kRequestUsart2Rx>;
using Link = g4::UsartDmaPort<Telemetry, LinkReceiver>;

inline constexpr std::uint32_t kLinkBaud = 921'600;
inline constexpr std::uint32_t kDacSafeCode = 0;  // 0 V: the stage at rest, no stress on the PZT

class Board {
 public:
  // Clocks first (everything below is timed from them), then pins, then peripherals; the
  // control tick starts last, from start_tick().
  void init();
  // TIM6 runs on the APB1 timer clock, SYSCLK with APB1 at /1 (clock.hpp).
  void start_tick() { tick_.start<g4::kSysclkHz, kControlRateHz>(g4::kIrqTim6Dac); }

  Dac& dac() { return dac_; }
  Encoder& encoder() { return encoder_; }
  Tick& tick() { return tick_; }
  Cycles& cycles() { return cycles_; }
  // The link's transmit side; only the link runtime writes it (the telemetry frames among its
  // responses), never the control step.
  Telemetry& telemetry() { return link_.transmitter(); }
  Link& link() { return link_; }
  TimingPin& timing_pin() { return timing_pin_; }
  FaultLed& fault_led() { return fault_led_; }

 private:
  Dac dac_;
  Encoder encoder_;
  Tick tick_;
  Cycles cycles_;
  Link link_;
  TimingPin timing_pin_;
  FaultLed fault_led_;
};
static_assert(app::ServoBoard<Board>);
static_assert(app::LinkPort<Link>);

Board& board();

}  // namespace nanoservo::board::nucleo_g474
