#pragma once
// Exact 32x64-bit fixed-point helpers for the Q31 kernels. Every operation here is defined for
// all inputs the kernels can produce (no signed overflow, no shift of a negative value to the
// left, shift counts in [0, 63]); the kernels' range proofs rely on the stated bounds.
#include <cstdint>

namespace nanoservo::numeric {

// floor(m * w / 2^shift) for shift in [0, 32], exact, with two 32x32->64 signed multiplies
// (SMULL on the MCU). w = wh * 2^32 + wl with wl the low word read as signed, so
// wh = (w + 2^31) >> 32; then m * w / 2^shift = m * wh * 2^(32 - shift) + m * wl / 2^shift and
// the first term is an integer. Needs w < 2^63 - 2^31 (so wh fits 32 bits) and
// |m * wh| * 2^(32 - shift) < 2^62, which callers guarantee by bounding |w|.
//
// Where the compiler has a 128-bit integer (x86-64 and other 64-bit hosts, never the MCU) the
// same floor is one widening multiply and a shift: both forms compute floor(m * w / 2^shift)
// exactly for every input that meets the bounds above, so the results are bit-identical (the
// host-target equivalence tests compare them) and only the instruction count differs.
#if defined(__SIZEOF_INT128__)
__extension__ typedef __int128 WideProduct;
#endif

template <int kShift>
constexpr std::int64_t mul_32x64_floor(std::int32_t m, std::int64_t w) {
  static_assert(kShift >= 0 && kShift <= 32);
#if defined(__SIZEOF_INT128__)
  return static_cast<std::int64_t>((static_cast<WideProduct>(m) * w) >> kShift);
#else
  const auto wh = static_cast<std::int32_t>((static_cast<std::uint64_t>(w) + 0x80000000U) >> 32);
  const auto wl = static_cast<std::int32_t>(static_cast<std::uint32_t>(w));
  const std::int64_t hi = static_cast<std::int64_t>(wh) * m;
  const std::int64_t lo = static_cast<std::int64_t>(wl) * m;
  return hi * (std::int64_t{1} << (32 - kShift)) + (lo >> kShift);
#endif
}

// Branch-free min, max and clamp for |a - b| < 2^63 (all callers stay below 2^62). On the MCU a
// mask from the sign of the difference selects, so GCC cannot turn the select into a branch (it
// did for the plain ternary on Cortex-M3 at -Os), and the instruction path never depends on the
// data. Hosts with a conditional-move instruction (x86-64 cmov, AArch64 csel) use the plain
// comparisons, which GCC compiles to those selects in fewer instructions; the values are the
// same (a < b gives a - b < 0 and the mask form returns a), and the callgrind constant-time
// test (tests/firmware-kernels/constant_time) guards that no branch appears.
#if defined(__x86_64__) || defined(__aarch64__)
inline constexpr bool kHostConditionalSelect = true;
#else
inline constexpr bool kHostConditionalSelect = false;
#endif
// A 64-bit shift by a run-time count is one instruction on these hosts (a libcall or a
// branch-free sequence of about eight on the MCU), so kernels may prefer it to a multiply.
inline constexpr bool kNative64BitShift = kHostConditionalSelect;

// Hosts with 64-bit registers, a 128-bit product and the two properties above run the Q31
// kernels on 64-bit words (section_q31_host.hpp, "Host form"): mantissas, input states and the
// samples passed between sections are held as int64, so no operand needs a sign-extending load,
// and a feedback product's two floors become one 128-bit shift. The MCU keeps 32-bit words.
// The macro is the same condition for the preprocessor: section_q31.hpp includes the host form
// only where it holds, so an MCU build never reads it.
#if defined(__SIZEOF_INT128__) && (defined(__x86_64__) || defined(__aarch64__))
#define NANOSERVO_HOST_WIDE_WORDS 1
#else
#define NANOSERVO_HOST_WIDE_WORDS 0
#endif
inline constexpr bool kHostWideWords = NANOSERVO_HOST_WIDE_WORDS == 1;
// ARMv7-M and ARMv7E-M run the Q31 kernels of section_q31_armv7m.hpp (inline assembly).
#if !NANOSERVO_HOST_WIDE_WORDS && (defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__))
#define NANOSERVO_ARMV7M_KERNELS 1
#else
#define NANOSERVO_ARMV7M_KERNELS 0
#endif
inline constexpr bool kArmv7mKernels = NANOSERVO_ARMV7M_KERNELS == 1;
static_assert(!kHostWideWords || kNative64BitShift);

#if defined(__SIZEOF_INT128__)
// floor(m * w / 2^kShift) for kShift in [0, 63], exact: one widening multiply and one shift of
// the 128-bit product. The caller guarantees that the result fits 64 bits (|m| < 2^31 and
// |w| <= 2^63 give |m * w| < 2^94, so kShift >= 31 always suffices). floor(floor(p / 2^a) /
// 2^b) = floor(p / 2^(a + b)) for integers, so one shift by a + b replaces two.
template <int kShift>
constexpr std::int64_t mul_wide_floor(std::int64_t m, std::int64_t w) {
  static_assert(kShift >= 0 && kShift <= 63);
  return static_cast<std::int64_t>((static_cast<WideProduct>(m) * w) >> kShift);
}

// floor(v / 2^k) for k in [2, 60] as the high word of the 128-bit product v * 2^(64 - k), with
// power = 2^(64 - k) precomputed (at most 2^62, so it is a positive int64): v * 2^(64 - k) is
// exact, and its high word is floor(v * 2^(64 - k) / 2^64). One widening multiply with a memory
// operand instead of loading a run-time shift count into CL and shifting.
constexpr std::int64_t floor_by_power(std::int64_t v, std::int64_t power) {
  return static_cast<std::int64_t>((static_cast<WideProduct>(v) * power) >> 64);
}
#endif

constexpr std::int64_t min64(std::int64_t a, std::int64_t b) {
  if constexpr (kHostConditionalSelect) return a < b ? a : b;
  const std::int64_t d = a - b;
  return b + (d & (d >> 63));
}

constexpr std::int64_t max64(std::int64_t a, std::int64_t b) {
  if constexpr (kHostConditionalSelect) return a < b ? b : a;
  const std::int64_t d = a - b;
  return a - (d & (d >> 63));
}

// Requires lo <= hi. On hosts with selects both bounds are compared with v itself, so the two
// compares run in parallel and v reaches the result through two selects instead of a select, a
// compare and a select (one cycle less on the sections' input-to-output path); the value is
// max(min(v, hi), lo) in both forms.
constexpr std::int64_t clamp64(std::int64_t v, std::int64_t lo, std::int64_t hi) {
  if constexpr (kHostConditionalSelect) {
    const std::int64_t upper = v > hi ? hi : v;
    return v < lo ? lo : upper;
  }
  return max64(min64(v, hi), lo);
}

// 1 if a != b, else 0, without a branch (a compare and a set-on-condition on the hosts above).
constexpr std::uint32_t differs(std::int64_t a, std::int64_t b) {
  if constexpr (kHostConditionalSelect) return a != b ? 1U : 0U;
  const auto x = static_cast<std::uint64_t>(a ^ b);
  return static_cast<std::uint32_t>((x | (0U - x)) >> 63);
}

// 1 if v lies outside [low, low + span] (span >= 0), else 0: v - low read as unsigned exceeds
// span exactly when v < low (it wraps to at least 2^63) or v > low + span. One subtract, one
// compare and an add-with-carry on x86-64, where differs() after a clamp needs a set and a
// zero-extension more. Needs |v - low| < 2^63.
constexpr std::uint32_t outside(std::int64_t v, std::int64_t low, std::int64_t span) {
  return static_cast<std::uint64_t>(v - low) > static_cast<std::uint64_t>(span) ? 1U : 0U;
}

// ---- Counted clamps on hosts: predicted branches ------------------------------------------------
// clamp64 with the saturation count, for the host form of the Q31 kernels (section_q31_host.hpp)
// and the controller's intermediate sums. A clamp that acts is a kernel saturation, which the
// supervisor turns into a kAccumulatorSaturation fault (threshold 0 by default), so in a healthy
// run none acts. As selects, each clamp put its compares and two conditional moves on the path
// from a section's input to its output, and that path binds the host loop's time (the robust
// loop's latency chain θ2 -> e -> K -> internal model -> u -> ũ -> θ2 crosses 15 of them per
// sample). As a predicted branch the test runs beside the path. The value is the same either
// way (the cold path is clamp64 and counts one), so outputs, states and counts stay bit-identical
// to the MCU form; only the time of a sample in which a clamp acts differs. The MCU keeps the
// branch-free selects: its step is constant-time, checked by instruction counts under QEMU
// (tests/target).
[[gnu::cold, gnu::noinline]] constexpr std::int64_t clamp_acted(std::int64_t v, std::int64_t lo,
                                                                std::int64_t hi,
                                                                std::uint32_t& saturations) {
  saturations += 1;
  return clamp64(v, lo, hi);
}

// clamp64(v, lo, hi), adding 1 to saturations when the clamp acts; span = hi - lo >= 0.
[[gnu::always_inline]] constexpr std::int64_t clamp_counted(std::int64_t v, std::int64_t lo,
                                                            std::int64_t span, std::int64_t hi,
                                                            std::uint32_t& saturations) {
  if (outside(v, lo, span)) [[unlikely]] {
    return clamp_acted(v, lo, hi, saturations);
  }
  return v;
}

// v * 2^k for k in [0, 63] with two's-complement wrap, which callers rule out by range.
constexpr std::int64_t shift_left(std::int64_t v, unsigned k) {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(v) << k);
}

constexpr std::int32_t saturate_to_q31(std::int64_t v, std::uint32_t& saturations) {
  if constexpr (kHostConditionalSelect) {
    constexpr std::int64_t kSpan = std::int64_t{INT32_MAX} - INT32_MIN;
    return static_cast<std::int32_t>(clamp_counted(v, INT32_MIN, kSpan, INT32_MAX, saturations));
  }
  const std::int64_t c = clamp64(v, INT32_MIN, INT32_MAX);
  saturations += differs(c, v);
  return static_cast<std::int32_t>(c);
}

// ---- Saturating int32 sums with a count --------------------------------------------------------
// saturate_to_q31(a + b), saturate_to_q31(a - b) and saturate_to_q31(shift_left(a - b, k)) for
// int32 a, b and k in [0, 30], the same values and counts. On ARMv7-M the overflow flag of the
// 32-bit add or subtract decides (the result saturates towards the sign of a), and the shifted
// difference is tested in two words, in IT blocks: a constant instruction count. Elsewhere the
// 64-bit form. The equivalence is checked on the target (target.section_kernels).
[[gnu::always_inline]] inline std::int32_t add_saturating_q31(std::int32_t a, std::int32_t b,
                                                              std::uint32_t& count) {
#if NANOSERVO_ARMV7M_KERNELS
  std::int32_t r;
  __asm__(
      "adds %[r], %[a], %[b]\n\t"
      "ittt vs\n\t"
      "mvnvs %[r], %[a], asr #31\n\t"
      "eorvs %[r], %[r], #0x80000000\n\t"
      "addvs %[n], %[n], #1"
      : [r] "=&r"(r), [n] "+r"(count)
      : [a] "r"(a), [b] "r"(b)
      : "cc");
  return r;
#else
  return saturate_to_q31(std::int64_t{a} + b, count);
#endif
}

[[gnu::always_inline]] inline std::int32_t subtract_saturating_q31(std::int32_t a, std::int32_t b,
                                                                   std::uint32_t& count) {
#if NANOSERVO_ARMV7M_KERNELS
  std::int32_t r;
  __asm__(
      "subs %[r], %[a], %[b]\n\t"
      "ittt vs\n\t"
      "mvnvs %[r], %[a], asr #31\n\t"
      "eorvs %[r], %[r], #0x80000000\n\t"
      "addvs %[n], %[n], #1"
      : [r] "=&r"(r), [n] "+r"(count)
      : [a] "r"(a), [b] "r"(b)
      : "cc");
  return r;
#else
  return saturate_to_q31(std::int64_t{a} - b, count);
#endif
}

[[gnu::always_inline]] inline std::int32_t shifted_difference_saturating_q31(std::int32_t a,
                                                                             std::int32_t b,
                                                                             unsigned k,
                                                                             std::uint32_t& count) {
#if NANOSERVO_ARMV7M_KERNELS
  // d = a - b in 32 bits: it saturates if the subtraction overflows (V; then d != 0, so Z is
  // clear) or if d << k does not shift back to d; the bound is chosen by the sign of the true
  // difference (LT after the subtraction).
  std::int32_t d;
  std::int32_t e;
  std::int32_t bound;
  std::int32_t back;
  __asm__(
      "subs %[d], %[a], %[b]\n\t"
      "mvn %[bound], #0x80000000\n\t"
      "it lt\n\t"
      "movlt %[bound], #0x80000000\n\t"
      "lsl %[e], %[d], %[k]\n\t"
      "asr %[back], %[e], %[k]\n\t"
      "it vc\n\t"
      "cmpvc %[back], %[d]\n\t"
      "itt ne\n\t"
      "movne %[e], %[bound]\n\t"
      "addne %[n], %[n], #1"
      : [d] "=&r"(d), [e] "=&r"(e), [bound] "=&r"(bound), [back] "=&r"(back), [n] "+r"(count)
      : [a] "r"(a), [b] "r"(b), [k] "r"(k)
      : "cc");
  return e;
#else
  return saturate_to_q31(shift_left(std::int64_t{a} - b, k), count);
#endif
}

}  // namespace nanoservo::numeric
