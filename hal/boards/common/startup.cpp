// Reset handler shared by all Cortex-M3/M4 boards: FPU enable with flush-to-zero, .data copy,
// .bss clear, static constructors, main(). The linker script (sections.ld) provides the symbols.
#include <cstdint>

#include "board_hooks.hpp"
#include "nanoservo/hal/cortex_m/core_registers.hpp"
#include "nanoservo/hal/float_environment.hpp"

extern "C" {
extern std::uint32_t _sidata[];  // .data load address in flash
extern std::uint32_t _sdata[];
extern std::uint32_t _edata[];
extern std::uint32_t _sbss[];
extern std::uint32_t _ebss[];
using InitFunction = void (*)();
extern InitFunction __init_array_start[];
extern InitFunction __init_array_end[];
[[noreturn]] void Reset_Handler();
}

// ISO C++ forbids calling main(); the application's main is reached through its symbol.
extern "C" int application_main() __asm__("main");

namespace {

void enable_fpu() {
#if defined(__ARM_FP)
  // The FPU must be on before the first floating-point instruction, including any the
  // compiler places in the copy loops below.
  using namespace nanoservo::hal;
  auto* cpacr = reinterpret_cast<volatile std::uint32_t*>(cortex_m::kScbCpacr);
  *cpacr = *cpacr | cortex_m::kCpacrFpuFullAccess;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
  // Flush-to-zero (hal/float_environment.hpp) for this thread-mode context and, through
  // FPDSCR, for every FP context an exception handler creates: the 20 kHz ISR's FPSCR is loaded
  // from FPDSCR when its first FP instruction runs (automatic state preservation,
  // FPCCR.ASPEN = 1 at reset), not inherited from the interrupted code.
  auto* fpdscr = reinterpret_cast<volatile std::uint32_t*>(kFpdscr);
  *fpdscr = *fpdscr | kFlushBits;
  write_float_control(read_float_control() | kFlushBits);
#endif
}

void enable_fault_traps() {
  using namespace nanoservo::hal::cortex_m;
  auto* ccr = reinterpret_cast<volatile std::uint32_t*>(kScbCcr);
  *ccr = *ccr | kCcrDiv0Trap;
  auto* shcsr = reinterpret_cast<volatile std::uint32_t*>(kScbShcsr);
  *shcsr = *shcsr | kShcsrFaultEnables;
}

}  // namespace

extern "C" [[noreturn]] void Reset_Handler() {
  enable_fpu();
  // Volatile accesses keep GCC from turning these loops into memcpy/memset calls, which would
  // run before their own .data exists.
  volatile std::uint32_t* source = _sidata;
  for (volatile std::uint32_t* word = _sdata; word < _edata; ++word, ++source) *word = *source;
  for (volatile std::uint32_t* word = _sbss; word < _ebss; ++word) *word = 0U;
  enable_fault_traps();
  nanoservo::board::early_init();
  for (InitFunction* init = __init_array_start; init < __init_array_end; ++init) (*init)();
  nanoservo::board::exit(application_main());
}
