// Vector table for MPS2 AN385/AN386: 16 core exceptions and 32 external interrupts (CMSDK
// UARTs, timers, ...), all external ones routed to the default handler.
#include <array>
#include <cstdint>

#include "exception_handlers.hpp"

extern "C" {
void SVC_Handler() {
  Default_Handler();
}
void PendSV_Handler() {
  Default_Handler();
}
__attribute__((weak)) void SysTick_Handler() {}
}

namespace {
constexpr std::size_t kExternalInterrupts = 32;
using VectorTable = nanoservo::board::VectorTable<kExternalInterrupts>;
}  // namespace

__attribute__((section(".isr_vector"), used)) constinit const VectorTable vector_table{
    _estack, nanoservo::board::core_exception_handlers<kExternalInterrupts>()};
