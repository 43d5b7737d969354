#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

// Declarations for the vector tables of every board.
extern "C" {
extern std::uint32_t _estack[];  // initial stack pointer (sections.ld)
using ExceptionHandler = void (*)();
[[noreturn]] void Reset_Handler();
[[noreturn]] void NMI_Handler();
[[noreturn]] void HardFault_Handler();
[[noreturn]] void MemManage_Handler();
[[noreturn]] void BusFault_Handler();
[[noreturn]] void UsageFault_Handler();
[[noreturn]] void Default_Handler();
void SVC_Handler();
void PendSV_Handler();
void SysTick_Handler();
}

namespace nanoservo::board {

// The vector table the linker places at .isr_vector: the initial stack pointer, the 15 core
// exception entries of the ARMv7-M vector table and the board's kInterrupts external ones.
template <std::size_t kInterrupts>
struct VectorTable {
  std::uint32_t* initial_stack;
  std::array<ExceptionHandler, 15 + kInterrupts> handlers;
};

// The core exception entries every board shares, with each external interrupt routed to
// Default_Handler; a board then sets the interrupts it serves.
template <std::size_t kInterrupts>
constexpr std::array<ExceptionHandler, 15 + kInterrupts> core_exception_handlers() {
  std::array<ExceptionHandler, 15 + kInterrupts> h{};
  for (auto& entry : h) entry = Default_Handler;
  h[0] = Reset_Handler;
  h[1] = NMI_Handler;
  h[2] = HardFault_Handler;
  h[3] = MemManage_Handler;
  h[4] = BusFault_Handler;
  h[5] = UsageFault_Handler;
  h[6] = h[7] = h[8] = h[9] = nullptr;  // reserved
  h[10] = SVC_Handler;
  h[11] = Default_Handler;  // debug monitor
  h[12] = nullptr;          // reserved
  h[13] = PendSV_Handler;
  h[14] = SysTick_Handler;
  return h;
}

}  // namespace nanoservo::board
