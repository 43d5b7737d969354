#pragma once
// ARM CMSDK APB UART (the UARTs of the MPS2 FPGA images AN385/AN386, ARM DDI 0479 "Cortex-M
// System Design Kit", APB UART). Polled: blocking transmit (put, write: the TelemetrySink concept
// on the QEMU boards), and the non-blocking pair the command link needs (read, write_some: the
// LinkPort concept, app/board.hpp).
//
// Receive has a one-byte buffer (STATE.RXFULL, cleared by reading DATA); a byte that arrives while
// it is full sets STATE.RXOVERRUN and replaces it. Polled often enough that loses nothing on
// hardware; under QEMU it never loses a byte: the cmsdk-apb-uart model offers the character
// backend room for a byte only while RX is enabled and RXFULL is clear (hw/char/cmsdk-apb-uart.c,
// uart_can_receive()), so the host's bytes wait in the pty until the firmware has read DATA.
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/hal/register_bus.hpp"

namespace nanoservo::hal::cmsdk {

struct UartLayout {
  std::uint32_t data;
  std::uint32_t state;
  std::uint32_t ctrl;
  std::uint32_t intstatus;  // write 1 to clear
  std::uint32_t bauddiv;
};
static_assert(offsetof(UartLayout, state) == 0x04);
static_assert(offsetof(UartLayout, ctrl) == 0x08);
static_assert(offsetof(UartLayout, bauddiv) == 0x10);

inline constexpr std::uint32_t kUartStateTxFull = 1U << 0;
inline constexpr std::uint32_t kUartStateRxFull = 1U << 1;
inline constexpr std::uint32_t kUartCtrlTxEnable = 1U << 0;
inline constexpr std::uint32_t kUartCtrlRxEnable = 1U << 1;
inline constexpr std::uint32_t kUartMinimumBaudDivider = 16U;  // hardware lower limit

template <RegisterBus Bus, std::uintptr_t kBase>
class Uart {
 public:
  static constexpr std::uintptr_t kData = kBase + offsetof(UartLayout, data);
  static constexpr std::uintptr_t kState = kBase + offsetof(UartLayout, state);
  static constexpr std::uintptr_t kCtrl = kBase + offsetof(UartLayout, ctrl);
  static constexpr std::uintptr_t kBaudDiv = kBase + offsetof(UartLayout, bauddiv);

  // The divider is clamped to the hardware minimum rather than programming an invalid value.
  // `receive` enables the receiver as well (the command link); the console only transmits.
  static void init(std::uint32_t peripheral_clock_hz, std::uint32_t baud, bool receive = false) {
    std::uint32_t divider = peripheral_clock_hz / baud;
    if (divider < kUartMinimumBaudDivider) divider = kUartMinimumBaudDivider;
    Bus::write(kBaudDiv, divider);
    Bus::write(kCtrl, kUartCtrlTxEnable | (receive ? kUartCtrlRxEnable : 0U));
  }

  static void put(char c) {
    wait_until_clear<Bus>(kState, kUartStateTxFull);
    Bus::write(kData, static_cast<std::uint8_t>(c));
  }

  std::size_t write(std::span<const std::byte> bytes) {
    for (const std::byte b : bytes) put(static_cast<char>(b));
    return bytes.size();
  }

  // Non-blocking: the bytes received so far, at most into.size(). One STATE read per byte, and
  // a DATA read only when RXFULL says a byte is there.
  static std::size_t read(std::span<std::byte> into) {
    std::size_t n = 0;
    while (n < into.size() && (Bus::read(kState) & kUartStateRxFull) != 0U) {
      into[n++] = static_cast<std::byte>(Bus::read(kData) & 0xFFU);
    }
    return n;
  }

  // Non-blocking: writes bytes while the transmitter has room, returns how many it took.
  static std::size_t write_some(std::span<const std::byte> bytes) {
    std::size_t n = 0;
    while (n < bytes.size() && (Bus::read(kState) & kUartStateTxFull) == 0U) {
      Bus::write(kData, static_cast<std::uint8_t>(bytes[n++]));
    }
    return n;
  }
};

}  // namespace nanoservo::hal::cmsdk
