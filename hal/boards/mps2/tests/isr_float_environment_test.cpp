// The float semantics an exception handler computes with, measured in one: the 20 kHz control
// ISR must run its float32 step flushed to zero on the Cortex-M4F (hal/float_environment.hpp),
// whatever thread mode does with its own FPSCR, and with gradual underflow on the soft-float
// Cortex-M3. The PIL and determinism images only run thread-mode code, so this is the test that
// notices a lost FPDSCR.FZ write in the reset handler (hal/boards/common/startup.cpp).
//
// Why FPDSCR and not the interrupted code's FPSCR: with automatic FP state preservation
// (FPCCR.ASPEN = 1, FPCCR.LSPEN = 1 from reset) exception entry clears CONTROL.FPCA and, if the
// interrupted context had an active FP context, reserves its FP frame for lazy stacking. The
// handler's first FP instruction (VMRS included) then finds CONTROL.FPCA = 0 and creates a new
// FP context, loading FPSCR's AHP, DN, FZ and RMode from FPDSCR (ARMv7-M Architecture Reference
// Manual, DDI 0403E: B1.5.7 "Stack alignment on exception entry" for the FP frame and lazy
// preservation, B3.2.21 "Floating Point Context Control Register, FPCCR", B3.2.23 "Floating Point
// Default Status Control Register, FPDSCR", and the ExecuteFPCheck() pseudocode). Exception
// return restores the interrupted code's FPSCR from that frame.
//
// The handler is SysTick's (mps2/vectors.cpp declares it weak), pended from software through
// ICSR.PENDSTSET, so no timer runs and the exception is taken at a known point.
#include <array>
#include <bit>
#include <cfloat>
#include <cstddef>
#include <cstdint>

#include "nanoservo/hal/cortex_m/core_registers.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "target_test.hpp"

namespace {

using nanoservo::hal::kCanFlushToZero;
using nanoservo::hal::kFirmwareUnderflow;
using nanoservo::hal::kFlushBits;
using nanoservo::hal::Underflow;

// ICSR (ARMv7-M ARM B3.2.4): writing PENDSTSET pends SysTick.
constexpr std::uintptr_t kScbIcsr =
    nanoservo::hal::cortex_m::kScbBase + offsetof(nanoservo::hal::cortex_m::ScbLayout, icsr);
constexpr std::uint32_t kIcsrPendStSet = 1U << 26;

// The two ways flush-to-zero shows, each with an exact binary32 result under gradual underflow:
//   result flush:  FLT_MIN * 0.5 = 2^-127, a subnormal result (bits 0x00400000), flushed to +0;
//   operand flush: 2^-149 (the smallest subnormal, bits 0x00000001) * 2^30 = 2^-119, a normal
//                  result (bits 0x04000000) that only an operand read as +0 turns into +0.
constexpr std::uint32_t kGradualTinyProductBits = 0x0040'0000U;
constexpr std::uint32_t kGradualScaledSubnormalBits = 0x0400'0000U;
constexpr std::uint32_t kPositiveZeroBits = 0x0000'0000U;

// Volatile, so every multiplication runs at run time in the context under test.
volatile float smallest_normal = FLT_MIN;
volatile float one_half = 0.5F;
volatile float smallest_subnormal = std::bit_cast<float>(std::uint32_t{1});
volatile float two_to_the_30 = 0x1p30F;

volatile std::uint32_t handler_runs = 0;
volatile std::uint32_t handler_tiny_product_bits = 0xFFFF'FFFFU;
volatile std::uint32_t handler_scaled_subnormal_bits = 0xFFFF'FFFFU;
volatile std::uint32_t handler_float_control = 0;

std::uint32_t tiny_product_bits() {
  return std::bit_cast<std::uint32_t>(smallest_normal * one_half);
}

std::uint32_t scaled_subnormal_bits() {
  return std::bit_cast<std::uint32_t>(smallest_subnormal * two_to_the_30);
}

// Takes the pended SysTick before returning: DSB completes the ICSR write, ISB makes the core
// take the now-pending exception before the next instruction.
void run_handler_once() {
  *reinterpret_cast<volatile std::uint32_t*>(kScbIcsr) = kIcsrPendStSet;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
}

constexpr std::uint32_t expected_bits(Underflow mode, std::uint32_t gradual_bits) {
  return mode == Underflow::kFlushToZero ? kPositiveZeroBits : gradual_bits;
}

// Thread mode in `thread_mode` (a no-op on soft-float), one FP operation there so that the
// interrupted code owns an active FP context (CONTROL.FPCA = 1, as main's loop does), then the
// handler; afterwards the same operation in thread mode again.
void check_handler_while_thread_is(Underflow thread_mode) {
  const nanoservo::hal::ScopedFloatEnvironment thread_environment(thread_mode);
  const Underflow effective_thread_mode = kCanFlushToZero ? thread_mode : Underflow::kGradual;
  NS_EXPECT(tiny_product_bits() == expected_bits(effective_thread_mode, kGradualTinyProductBits));

  const std::uint32_t runs_before = handler_runs;
  run_handler_once();
  NS_EXPECT(handler_runs == runs_before + 1U);

  // The handler's context: flushed on the FPU build, gradual on soft-float, both exactly.
  NS_EXPECT(handler_tiny_product_bits ==
            expected_bits(kFirmwareUnderflow, kGradualTinyProductBits));
  NS_EXPECT(handler_scaled_subnormal_bits ==
            expected_bits(kFirmwareUnderflow, kGradualScaledSubnormalBits));
  // Control: the FZ bit itself, read inside the handler (read_float_control() is 0 without FPU).
  if constexpr (kCanFlushToZero) {
    NS_EXPECT((handler_float_control & kFlushBits) == kFlushBits);
  } else {
    NS_EXPECT(handler_float_control == 0U);
  }

  // Exception return gave thread mode its own FPSCR back: the handler's FZ did not leak.
  NS_EXPECT(tiny_product_bits() == expected_bits(effective_thread_mode, kGradualTinyProductBits));
  NS_EXPECT(scaled_subnormal_bits() ==
            expected_bits(effective_thread_mode, kGradualScaledSubnormalBits));
}

void handler_flushes_while_thread_flushes() {
  check_handler_while_thread_is(Underflow::kFlushToZero);
}

// The case that tells FPDSCR from inheritance: thread mode gradual, the handler still flushed.
void handler_flushes_while_thread_is_gradual() {
  check_handler_while_thread_is(Underflow::kGradual);
}

constexpr std::array kTests{
    nanoservo::target_test::TestCase{"handler_flushes_while_thread_flushes",
                                     handler_flushes_while_thread_flushes},
    nanoservo::target_test::TestCase{"handler_flushes_while_thread_is_gradual",
                                     handler_flushes_while_thread_is_gradual},
};

}  // namespace

extern "C" void SysTick_Handler() {
  handler_tiny_product_bits = tiny_product_bits();
  handler_scaled_subnormal_bits = scaled_subnormal_bits();
  handler_float_control = nanoservo::hal::read_float_control();
  handler_runs = handler_runs + 1U;
}

int main() {
  return nanoservo::target_test::run_tests("isr_float_environment", kTests);
}
