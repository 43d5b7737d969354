// Vector table for the STM32G474: 16 core exceptions and 102 interrupts (RM0440 Table 97).
// Only the control tick (TIM6, IRQ 54) has a handler; every other source is unexpected and
// latches a fault. The NMI first lets the controller store absorb an ECC error of its own.
#include <array>
#include <cstdint>

#include "controller_store.hpp"
#include "exception_handlers.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

extern "C" {
void TIM6_DAC_IRQHandler();  // the control step (the application defines it)
// A power cut during a save can leave a double word in the store's bank 2 whose ECC fails; a
// read of it raises the NMI. The read then reports failure and the store takes that slot as
// invalid (firmware/store/README.md, "On the STM32G474"); every other NMI is a fault.
void Store_NMI_Handler() {
  if (!nanoservo::board::nucleo_g474::StoreFlash::absorb_ecc_error()) NMI_Handler();
}
void SVC_Handler() {
  Default_Handler();
}
void PendSV_Handler() {
  Default_Handler();
}
void SysTick_Handler() {
  Default_Handler();
}
}

namespace {
constexpr std::size_t kInterrupts = nanoservo::hal::stm32g4::kInterruptCount;
using VectorTable = nanoservo::board::VectorTable<kInterrupts>;

constexpr std::array<ExceptionHandler, 15 + kInterrupts> make_handlers() {
  auto h = nanoservo::board::core_exception_handlers<kInterrupts>();
  h[1] = Store_NMI_Handler;
  h[15 + nanoservo::hal::stm32g4::kIrqTim6Dac] = TIM6_DAC_IRQHandler;
  return h;
}
}  // namespace

__attribute__((section(".isr_vector"), used)) constinit const VectorTable vector_table{
    _estack, make_handlers()};
