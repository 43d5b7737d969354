#pragma once
// The floating-point environment of the firmware's float32 loop: flush-to-zero, on the MCU and
// on the host, so both run the loop with one float semantics.
//
// Why: after a clip event the antiwindup filters θ1, θ2 (26), (37) decay from volts towards zero.
// With gradual underflow their states end in the subnormal range (below 1.2e-38 V, physically
// nothing), where a·x rounds back to x for 0.5 < a < 1 and the state sits there for good. A
// Cortex-M4F handles subnormals in hardware at full speed, but an x86 core takes a microcode
// assist of 100+ cycles per subnormal operand, so the host step gets slow and data-dependent.
// Flushed, every float of the loop is normal or zero (a decaying first-order state ends at
// exactly 0), on the MCU and on the host alike.
//
// Where it is set:
//   Cortex-M with FPU  FPSCR.FZ (bit 24), set at reset by hal/boards/common/startup.cpp together
//                      with FPDSCR.FZ, the default FPSCR an exception handler (the 20 kHz ISR)
//                      gets when it creates a new FP context (ARMv7-M Architecture Reference
//                      Manual, "Flush-to-zero mode" and "Floating Point Default Status Control
//                      Register, FPDSCR"). The FPv4-SP unit is single precision only: double
//                      stays soft-float and keeps gradual underflow.
//   x86-64 host        MXCSR.FTZ (bit 15, tiny results become 0) and MXCSR.DAZ (bit 6,
//                      subnormal operands read as 0) (Intel SDM vol. 1, 10.2.3.3 and 10.2.3.4).
//   AArch64 host       FPCR.FZ (bit 24): flushes operands and results (Arm ARM for A-profile,
//                      FPCR).
//   Cortex-M3 and other soft-float builds: libgcc's float routines have no flush mode, so they
//                      keep gradual underflow (Underflow::kGradual, kCanFlushToZero false).
// The host variants take effect per thread: the scope below belongs on the thread that runs the
// step (SimBoard holds one for its lifetime, so construct the board on that thread).
//
// Semantic differences between the flush-to-zero modes (none matters unless a value is within
// one rounding of the smallest normal float, FLT_MIN = 2^-126 ≈ 1.2e-38):
//   - Tininess: the ARM FPU flushes results that are tiny *before* rounding (ARMv7-M ARM,
//     "Flush-to-zero mode"; the Cortex-M4F FPU descriptions: "before rounding form of tininess").
//     x86 SSE detects tininess *after* rounding (glibc sysdeps/x86/tininess.h:
//     TININESS_AFTER_ROUNDING 1), so an exact result in [(1 - 2^-25) FLT_MIN, FLT_MIN) is 0 on
//     the MCU and FLT_MIN on x86.
//   - Inputs: ARM FZ and x86 DAZ both read subnormal operands of arithmetic as signed zeros; the
//     sign-only operations (VABS, VNEG, VMOV; x86 andps/xorps) pass subnormals through on both.
//   - Width: MXCSR and FPCR flush double as well as float; on the Cortex-M4F double is soft-float
//     (gradual). The simulated plant's double states never come near 2.2e-308, so the PIL runs
//     stay bit-identical (tests/target, target.pil.*).
//   - The flushed zero keeps the sign of the result on all three.
#include <cstdint>

#if defined(__x86_64__)  // float arithmetic is SSE there (32-bit x86 may use the x87: not covered)
#include <xmmintrin.h>
#define NANOSERVO_FLOAT_ENV_X86 1
#elif defined(__aarch64__)
#define NANOSERVO_FLOAT_ENV_AARCH64 1
#elif defined(__arm__) && defined(__ARM_FP)
#define NANOSERVO_FLOAT_ENV_ARM_FPU 1
#elif !defined(__arm__)
#pragma message( \
    "nanoservo: no flush-to-zero control for this host architecture; the float32 loop runs with gradual underflow here (hal/float_environment.hpp)")
#endif

namespace nanoservo::hal {

enum class Underflow : std::uint8_t {
  kGradual,      // IEEE 754 subnormals
  kFlushToZero,  // subnormal operands and results of float arithmetic are (signed) zero
};

#if defined(NANOSERVO_FLOAT_ENV_X86)
using FloatControlWord = std::uint32_t;
inline constexpr FloatControlWord kFlushBits = (1U << 15) | (1U << 6);  // MXCSR FTZ | DAZ
inline FloatControlWord read_float_control() {
  return _mm_getcsr();
}
inline void write_float_control(FloatControlWord w) {
  _mm_setcsr(w);
}
#elif defined(NANOSERVO_FLOAT_ENV_AARCH64)
using FloatControlWord = std::uint64_t;
inline constexpr FloatControlWord kFlushBits = FloatControlWord{1} << 24;  // FPCR.FZ
inline FloatControlWord read_float_control() {
  FloatControlWord w = 0;
  __asm__ volatile("mrs %0, fpcr" : "=r"(w));
  return w;
}
inline void write_float_control(FloatControlWord w) {
  __asm__ volatile("msr fpcr, %0" : : "r"(w) : "memory");
}
#elif defined(NANOSERVO_FLOAT_ENV_ARM_FPU)
using FloatControlWord = std::uint32_t;
inline constexpr FloatControlWord kFlushBits = 1U << 24;  // FPSCR.FZ (FPDSCR.FZ: same bit)
// FPDSCR, the FPSCR defaults of a new FP context (System Control Space, ARMv7-M ARM).
inline constexpr std::uintptr_t kFpdscr = 0xE000'EF3CU;
inline FloatControlWord read_float_control() {
  FloatControlWord w = 0;
  __asm__ volatile("vmrs %0, fpscr" : "=r"(w));
  return w;
}
inline void write_float_control(FloatControlWord w) {
  __asm__ volatile("vmsr fpscr, %0" : : "r"(w) : "memory");
}
#else
using FloatControlWord = std::uint32_t;
inline constexpr FloatControlWord kFlushBits = 0;  // soft-float: nothing to set
inline FloatControlWord read_float_control() {
  return 0;
}
inline void write_float_control(FloatControlWord) {}
#endif

inline constexpr bool kCanFlushToZero = kFlushBits != 0;

// The float semantics the firmware's float32 loop has on this build: flush-to-zero wherever it
// can be set (the FPU cores and the host, which runs the loop as the FPU cores do), gradual
// underflow on soft-float cores.
inline constexpr Underflow kFirmwareUnderflow =
    kCanFlushToZero ? Underflow::kFlushToZero : Underflow::kGradual;

// The current thread's mode (kGradual where flushing cannot be set).
inline Underflow current_underflow() {
  return kCanFlushToZero && (read_float_control() & kFlushBits) == kFlushBits
             ? Underflow::kFlushToZero
             : Underflow::kGradual;
}

// Puts the current thread in `mode` for the scope's lifetime and then puts back the previous
// mode (only the flush bits: exception flags raised meanwhile stay raised). Scopes nest; end them
// in reverse order of creation. On a soft-float build it changes nothing.
class ScopedFloatEnvironment {
 public:
  explicit ScopedFloatEnvironment(Underflow mode)
      : saved_flush_bits_(read_float_control() & kFlushBits) {
    set_flush_bits(mode == Underflow::kFlushToZero ? kFlushBits : FloatControlWord{0});
  }
  ~ScopedFloatEnvironment() { set_flush_bits(saved_flush_bits_); }
  ScopedFloatEnvironment(const ScopedFloatEnvironment&) = delete;
  ScopedFloatEnvironment& operator=(const ScopedFloatEnvironment&) = delete;

 private:
  static void set_flush_bits(FloatControlWord bits) {
    if constexpr (kCanFlushToZero) write_float_control((read_float_control() & ~kFlushBits) | bits);
  }

  FloatControlWord saved_flush_bits_;
};

// What a simulated board (sim/sim_board.hpp) holds for its lifetime. On a host: the scope above.
// On an M-profile core (the processor-in-the-loop image) nothing: the reset handler already set
// the core's environment for every context, and a board there is static and never destroyed,
// so a destructor would only add an atexit registration to the image.
#if defined(__ARM_ARCH_PROFILE) && __ARM_ARCH_PROFILE == 'M'
class BoardFloatEnvironment {
 public:
  explicit constexpr BoardFloatEnvironment(Underflow) {}
};
#else
using BoardFloatEnvironment = ScopedFloatEnvironment;
#endif

}  // namespace nanoservo::hal
