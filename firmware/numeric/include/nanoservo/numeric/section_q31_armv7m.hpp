#pragma once
// The Q31 kernels of section_q31.hpp for ARMv7-M (Cortex-M3) and ARMv7E-M (Cortex-M4F), in
// inline assembly: the same integers as the portable kernels (the header contract of
// section_q31.hpp: accumulator width, floors, clamps, rounding, saturation counts), with the
// long multiplies the core has (SMULL, SMLAL, UMULL), LDM of the operands in the order the
// kernel uses them, and conditional moves in IT blocks for the clamps, so every sample executes
// the same instructions. The portable kernels stay the reference: hal/boards/mps2/tests
// (target.section_kernels) runs both on the target over 10^6 random samples per section kind
// and asserts equal outputs, states and saturation counts. Only round-to-nearest is implemented
// here; truncation is a host-side experiment (kernel_accuracy_test.cpp).
//
// ---- kBiquad --------------------------------------------------------------------------------
// The feedback state is kept as V = Y / 4 (Y is the contract's 1.63 state, a multiple of
// 2^(postShift + 3), so V is exact), split as V = vh * 2^32 + (int32)vl, vh = hi(V + 2^31):
//   floor(a Y / 2^34) = floor(a V / 2^32) = a vh + hi(SMULL(a, vl))
// needs no shift, and -floor(..) = (-a) vh - hi(..): one SMLAL with the negated mantissa and one
// with -1. The feed-forward pair and the b2 term keep their floors: for P = b0 x + b1 x1 and
// Q = b2 x2, floor(P / 4) + floor(Q / 4) = (hi(P) + hi(Q)) 2^30 + (lo(P) >> 2) + (lo(Q) >> 2),
// the last two below 2^30 each, so their sum is one 32-bit add and the high words two SMLALs. The
// accumulator is clamped to [L, H] (section_q31.hpp); L = -2^(60 - postShift) has a zero low
// word, and H + 1's low word is L's high word. Then V = acc * 2^(postShift + 1) and the output
// round(Y / 2^32) = floor((V + 2^29) / 2^30).
//
// ---- kDelta1, kDelta2 (narrow exponents) -----------------------------------------------------
// d x = floor(m x / 2^s), s = 4 - e <= 32: with M = m 2^(32 - s) (exact, below 2^61) it is
// floor(M x / 2^32) = x Mh + hi(SMULL(x, Ml)), M = Mh 2^32 + (int32)Ml.
// c Yc = floor(m Yc / 2^(29 + k)), k = 2 - e <= 31: with Z = 16 Yc (|Z| <= 2^62) and
// F = floor(m Z / 2^32) (as above) it is floor(F / 2^(k + 1)) = Fh P + hi(UMULL(Fl, P)),
// P = 2^(31 - k), F = Fh 2^32 + (uint32)Fl; the negated term uses -P in the SMLAL (P <= 2^31,
// so -P is an int32) and subtracts the high word, which is below 2^31. Every step is an exact
// integer identity, so the values are those of the contract. Exponents below these ranges
// (d: e < -28, c: e < -29; no shipped design has them) run the portable kernel on the same
// words (`fast` false), chosen by the coefficients only.
#include <array>
#include <concepts>
#include <cstdint>

#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo::numeric {

// Word offsets of the fast layouts (the order the kernels' LDMs walk them).
namespace armv7m {
inline constexpr std::size_t kWords = 17;  // the biquad's and the δ2's
// kBiquad: b0 b1 b2 2^30 x1 x2 | a1 -a1 a2 -a2 v1l v1h v2l v2h | lh hh 2^(postShift + 1)
inline constexpr std::size_t kBiquadX1 = 4;
inline constexpr std::size_t kBiquadV1 = 10;
inline constexpr std::size_t kBiquadV2 = 12;
// δ: w1 (lo, hi) w2 (lo, hi) | M0l M0h 1 | M1l M1h | [δ2: M2l M2h] | m3 P3 -P3 | [δ2: m4 P4 -P4]
// The portable fallback keeps w1 w2 and then m[0..4] and the five shifts (one byte each).
inline constexpr std::size_t kDeltaW1 = 0;
inline constexpr std::size_t kDeltaW2 = 2;
inline constexpr std::size_t kDeltaFallbackM = 4;
inline constexpr std::size_t kDeltaFallbackShift = 9;
}  // namespace armv7m

// The kernels walk a cascade's sections with one pointer: each kernel's LDMs end at the next
// section, the word after w (kind, fast) included.
struct PreparedSectionQ31Armv7m {
  std::array<std::int32_t, armv7m::kWords> w{};
  SectionKind kind = SectionKind::kBiquad;
  bool fast = true;  // δ: every exponent in the narrow range (header comment)
};
static_assert(sizeof(PreparedSectionQ31Armv7m) == 4 * (armv7m::kWords + 1));

namespace armv7m {

constexpr std::int32_t low_word(std::int64_t v) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(v)));
}
// hi(v + 2^31): the high word that pairs with the low word read as signed.
constexpr std::int32_t split_high(std::int64_t v) {
  return static_cast<std::int32_t>((v + (std::int64_t{1} << 31)) >> 32);
}
constexpr std::int64_t join(std::int32_t low, std::int32_t high) {
  return static_cast<std::int64_t>(high) * (std::int64_t{1} << 32) + low;
}
constexpr std::int64_t join_unsigned(std::int32_t low, std::int32_t high) {
  return static_cast<std::int64_t>(high) * (std::int64_t{1} << 32) +
         static_cast<std::uint32_t>(low);
}
constexpr std::int32_t bits_of(std::uint32_t v) {
  return static_cast<std::int32_t>(v);
}

constexpr void prepare_biquad(const PreparedSectionQ31Portable& p, PreparedSectionQ31Armv7m& a) {
  const auto& m = p.m;
  // state_scale = 2^(postShift + 3); clip_low = -2^(60 - postShift), high word -2^(28 - ps).
  const std::int32_t lh = static_cast<std::int32_t>(p.clip_low >> 32);
  const std::int32_t hh = static_cast<std::int32_t>(p.clip_high >> 32);
  a.w = {m[0],
         m[1],
         m[2],
         1 << 30,
         0,
         0,
         m[3],
         -m[3],
         m[4],
         -m[4],
         0,
         0,
         0,
         0,
         lh,
         hh,
         static_cast<std::int32_t>(p.state_scale / 4)};
}

// Narrow range of the fast δ kernel (header comment).
constexpr bool delta_is_narrow(const PreparedSectionQ31Portable& p) {
  for (std::size_t i = 0; i < 3; ++i) {
    if (p.shift[i] > 32) return false;
  }
  return p.shift[3] <= 31 && p.shift[4] <= 31;
}

// M = m 2^(32 - s) as (low, high) with the high word of M + 2^31.
constexpr void put_d(std::size_t at, std::int32_t m, unsigned shift, PreparedSectionQ31Armv7m& a) {
  const std::int64_t big = static_cast<std::int64_t>(m) * (std::int64_t{1} << (32 - shift));
  a.w[at] = low_word(big);
  a.w[at + 1] = split_high(big);
}

// m, P = 2^(31 - k), -P.
constexpr void put_c(std::size_t at, std::int32_t m, unsigned k, PreparedSectionQ31Armv7m& a) {
  const std::uint32_t power = std::uint32_t{1} << (31 - k);
  a.w[at] = m;
  a.w[at + 1] = bits_of(power);
  a.w[at + 2] = bits_of(0U - power);
}

constexpr void prepare_delta(const PreparedSectionQ31Portable& p, PreparedSectionQ31Armv7m& a) {
  a.fast = delta_is_narrow(p);
  if (!a.fast) {
    for (std::size_t i = 0; i < 5; ++i) a.w[kDeltaFallbackM + i] = p.m[i];
    a.w[kDeltaFallbackShift] = bits_of(p.shift[0] | (p.shift[1] << 8U) | (p.shift[2] << 16U) |
                                       (static_cast<std::uint32_t>(p.shift[3]) << 24U));
    a.w[kDeltaFallbackShift + 1] = p.shift[4];
    return;
  }
  put_d(4, p.m[0], p.shift[0], a);
  a.w[6] = 1;
  put_d(7, p.m[1], p.shift[1], a);
  if (a.kind == SectionKind::kDelta1) {
    put_c(9, p.m[3], p.shift[3], a);
    return;
  }
  put_d(9, p.m[2], p.shift[2], a);
  put_c(11, p.m[3], p.shift[3], a);
  put_c(14, p.m[4], p.shift[4], a);
}

// The portable form of a fallback δ section, its state included.
inline PreparedSectionQ31Portable fallback_delta(const PreparedSectionQ31Armv7m& a) {
  PreparedSectionQ31Portable p;
  p.kind = SectionKind::kDelta2;
  for (std::size_t i = 0; i < 5; ++i) p.m[i] = a.w[kDeltaFallbackM + i];
  const auto packed = static_cast<std::uint32_t>(a.w[kDeltaFallbackShift]);
  for (std::size_t i = 0; i < 4; ++i) p.shift[i] = static_cast<std::uint8_t>(packed >> (8 * i));
  p.shift[4] = static_cast<std::uint8_t>(a.w[kDeltaFallbackShift + 1]);
  p.w1 = join_unsigned(a.w[kDeltaW1], a.w[kDeltaW1 + 1]);
  p.w2 = join_unsigned(a.w[kDeltaW2], a.w[kDeltaW2 + 1]);
  return p;
}

}  // namespace armv7m

// Requires validate(s) == kOk.
constexpr PreparedSectionQ31Armv7m prepare_armv7m(const SectionQ31& s) {
  const PreparedSectionQ31Portable p = prepare_portable(s);
  PreparedSectionQ31Armv7m a;
  a.kind = s.kind;
  if (s.kind == SectionKind::kBiquad) {
    armv7m::prepare_biquad(p, a);
  } else {
    armv7m::prepare_delta(p, a);
  }
  return a;
}

// The zero state, as after prepare.
constexpr void clear_state(PreparedSectionQ31Armv7m& s) {
  if (s.kind == SectionKind::kBiquad) {
    for (std::size_t i = armv7m::kBiquadX1; i < armv7m::kBiquadX1 + 2; ++i) s.w[i] = 0;
    for (std::size_t i = armv7m::kBiquadV1; i < armv7m::kBiquadV2 + 2; ++i) s.w[i] = 0;
  } else {
    for (std::size_t i = armv7m::kDeltaW1; i < armv7m::kDeltaW2 + 2; ++i) s.w[i] = 0;
  }
}

// The contract's state words of a section (x1, x2, w1 = Y1 or S1, w2 = Y2 or S2), for the
// equivalence test.
struct Q31ContractState {
  std::int32_t x1 = 0;
  std::int32_t x2 = 0;
  std::int64_t w1 = 0;
  std::int64_t w2 = 0;
};

constexpr Q31ContractState contract_state(const PreparedSectionQ31Armv7m& s) {
  using namespace armv7m;
  if (s.kind == SectionKind::kBiquad) {
    return {s.w[kBiquadX1], s.w[kBiquadX1 + 1], 4 * join(s.w[kBiquadV1], s.w[kBiquadV1 + 1]),
            4 * join(s.w[kBiquadV2], s.w[kBiquadV2 + 1])};
  }
  return {0, 0, join_unsigned(s.w[kDeltaW1], s.w[kDeltaW1 + 1]),
          join_unsigned(s.w[kDeltaW2], s.w[kDeltaW2 + 1])};
}

constexpr Q31ContractState contract_state(const PreparedSectionQ31Portable& s) {
  return {s.x1, s.x2, s.w1, s.w2};
}

// ---- The kernels ------------------------------------------------------------------------------
// Each is one asm statement over r4-r12 and lr (clobbered, so the step saves them once), the
// section pointer (advanced by the LDMs), the sample and the saturation count in registers the
// compiler chooses among r0-r3. The words are a memory operand, so the compiler keeps no copy of
// them across the statement.
#define NANOSERVO_ARMV7M_CLOBBERS \
  "r4", "r5", "r6", "r7", "r8", "r9", "r10", "r11", "r12", "lr", "cc"

// p points at the section and is left at the next one.
[[gnu::always_inline]] inline std::int32_t step_biquad_armv7m(PreparedSectionQ31Armv7m*& p,
                                                              std::int32_t x,
                                                              std::uint32_t& saturations) {
  PreparedSectionQ31Armv7m& s = *p;
  std::uint32_t n = saturations;
  __asm__(
      // b2 x2 in r10:r12, b0 x + b1 x1 in r6:r9; x1, x2 <- x, x1
      "ldm %[p]!, {r4, r5, r6, r7, r8, r9}\n\t"
      "smull r10, r12, r6, r9\n\t"
      "smull r6, r9, r4, %[x]\n\t"
      "smlal r6, r9, r5, r8\n\t"
      "strd %[x], r8, [%[p], #-8]\n\t"
      // acc = floor((b0 x + b1 x1) / 4) + floor(b2 x2 / 4): the two low words shifted by 2 sum
      // below 2^31, the high words enter times 2^30
      "lsrs r10, r10, #2\n\t"
      "add r10, r10, r6, lsr #2\n\t"
      "mov r11, #0\n\t"
      "smlal r10, r11, r9, r7\n\t"
      "smlal r10, r11, r12, r7\n\t"
      // acc -= floor(a1 V1 / 2^32) + floor(a2 V2 / 2^32); V2 <- V1
      "ldm %[p]!, {r4, r5, r6, r7, r8, r9, r12, lr}\n\t"
      "strd r8, r9, [%[p], #-8]\n\t"
      "smull r4, r8, r4, r8\n\t"
      "mvn r4, #0\n\t"
      "smlal r10, r11, r8, r4\n\t"
      "smlal r10, r11, r5, r9\n\t"
      "smull r5, r12, r6, r12\n\t"
      "smlal r10, r11, r12, r4\n\t"
      "smlal r10, r11, r7, lr\n\t"
      // clamp to [L, H], one count per side that acts
      "ldm %[p]!, {r4, r5, r6, r7}\n\t"  // r7: the kind word, skipped
      "cmp r11, r4\n\t"
      "ittt lt\n\t"
      "movlt r10, #0\n\t"
      "movlt r11, r4\n\t"
      "addlt %[n], %[n], #1\n\t"
      "subs r7, r10, r4\n\t"
      "sbcs r7, r11, r5\n\t"
      "ittt ge\n\t"
      "subge r10, r4, #1\n\t"
      "movge r11, r5\n\t"
      "addge %[n], %[n], #1\n\t"
      // V = acc 2^(postShift + 1); output floor((V + 2^29) / 2^30); V1 <- V (split)
      "umull r7, r8, r10, r6\n\t"
      "mla r8, r11, r6, r8\n\t"
      "adds r9, r7, #0x20000000\n\t"
      "adc r12, r8, #0\n\t"
      "lsrs r9, r9, #30\n\t"
      "orr %[x], r9, r12, lsl #2\n\t"
      "add r8, r8, r7, lsr #31\n\t"
      "strd r7, r8, [%[p], #-32]"
      : [p] "+r"(p), [x] "+r"(x), [n] "+r"(n), "+m"(s)
      :
      : NANOSERVO_ARMV7M_CLOBBERS);
  saturations = n;
  return x;
}

// The δ kernel's pieces (header comment); r4:r5 y, r8:r9 S1, r6:r7 S2.
#define NANOSERVO_ARMV7M_D_TERM(lo, hi) \
  "ldm %[p]!, {r10, r11}\n\t"           \
  "smull r10, lr, r10, %[x]\n\t"        \
  "smlal " lo ", " hi                   \
  ", lr, r12\n\t"                       \
  "smlal " lo ", " hi ", %[x], r11\n\t"
#define NANOSERVO_ARMV7M_C_TERM(lo, hi) \
  "ldr r4, [%[p]], #4\n\t"              \
  "smull r11, lr, r4, r10\n\t"          \
  "asr r11, lr, #31\n\t"                \
  "smlal lr, r11, r4, r5\n\t"           \
  "ldm %[p]!, {r4, r12}\n\t"            \
  "umull lr, r4, lr, r4\n\t"            \
  "subs " lo ", " lo                    \
  ", r4\n\t"                            \
  "sbc " hi ", " hi                     \
  ", #0\n\t"                            \
  "smlal " lo ", " hi ", r11, r12\n\t"
// S clamped to [-2^60, 2^60]: below if the high word is below -2^28, above if S - 1 >= 2^60.
#define NANOSERVO_ARMV7M_STATE_CLAMP(lo, hi) \
  "cmp " hi                                  \
  ", #0xF0000000\n\t"                        \
  "ittt lt\n\t"                              \
  "movlt " lo                                \
  ", #0\n\t"                                 \
  "movlt " hi                                \
  ", #0xF0000000\n\t"                        \
  "addlt %[n], %[n], #1\n\t"                 \
  "subs r10, " lo                            \
  ", #1\n\t"                                 \
  "sbcs r10, " hi                            \
  ", #0x10000000\n\t"                        \
  "ittt ge\n\t"                              \
  "movge " lo                                \
  ", #0\n\t"                                 \
  "movge " hi                                \
  ", #0x10000000\n\t"                        \
  "addge %[n], %[n], #1\n\t"
// The last c term of a section: Zl (r10) is free after its product, so m, P and -P come in one
// LDM, with the kind word (into lr, overwritten) when the walk must cover it.
#define NANOSERVO_ARMV7M_LAST_C_TERM(lo, hi, list) \
  "ldm %[p]!, " list                               \
  "\n\t"                                           \
  "smull r10, lr, r4, r10\n\t"                     \
  "asr r10, lr, #31\n\t"                           \
  "smlal lr, r10, r4, r5\n\t"                      \
  "umull lr, r4, lr, r11\n\t"                      \
  "subs " lo ", " lo                               \
  ", r4\n\t"                                       \
  "sbc " hi ", " hi                                \
  ", #0\n\t"                                       \
  "smlal " lo ", " hi ", r10, r12\n\t"
#define NANOSERVO_ARMV7M_DELTA_HEAD \
  "ldm %[p]!, {r4, r5, r6, r7}\n\t" \
  "adds r8, r4, r6\n\t"             \
  "adc r9, r5, r7\n\t"              \
  "ldm %[p]!, {r10, r11, r12}\n\t"  \
  "smull r10, lr, r10, %[x]\n\t"    \
  "smlal r4, r5, lr, r12\n\t"       \
  "smlal r4, r5, %[x], r11\n\t" NANOSERVO_ARMV7M_D_TERM("r8", "r9")
// Yc = y clamped to [-2^58, 2^58 - 1 - 2^26] and the output (Yc + 2^26) >> 27: the lower clamp
// first; t = y + 2^26 gives the output, and t >= 2^58 (its high word alone) is the upper clamp,
// which sets Yc and the output (INT32_MAX) together. Then Z = 16 Yc in r10 (low) and r5 (high
// word of Z + 2^31).
#define NANOSERVO_ARMV7M_DELTA_OUTPUT \
  "cmp r5, #0xFC000000\n\t"           \
  "ittt lt\n\t"                       \
  "movlt r4, #0\n\t"                  \
  "movlt r5, #0xFC000000\n\t"         \
  "addlt %[n], %[n], #1\n\t"          \
  "adds r11, r4, #0x04000000\n\t"     \
  "adc r10, r5, #0\n\t"               \
  "lsrs r11, r11, #27\n\t"            \
  "orr %[x], r11, r10, lsl #5\n\t"    \
  "cmp r10, #0x04000000\n\t"          \
  "itttt ge\n\t"                      \
  "mvnge r4, #0x04000000\n\t"         \
  "mvnge r5, #0xFC000000\n\t"         \
  "mvnge %[x], #0x80000000\n\t"       \
  "addge %[n], %[n], #1\n\t"          \
  "lsls r10, r4, #4\n\t"              \
  "lsls r5, r5, #4\n\t"               \
  "orr r5, r5, r4, lsr #28\n\t"       \
  "add r5, r5, r10, lsr #31\n\t"

[[gnu::always_inline]] inline std::int32_t step_delta2_armv7m(PreparedSectionQ31Armv7m*& p,
                                                              std::int32_t x,
                                                              std::uint32_t& saturations) {
  PreparedSectionQ31Armv7m& s = *p;
  std::uint32_t n = saturations;
  __asm__(NANOSERVO_ARMV7M_DELTA_HEAD NANOSERVO_ARMV7M_D_TERM("r6", "r7")
              NANOSERVO_ARMV7M_DELTA_OUTPUT NANOSERVO_ARMV7M_C_TERM("r8", "r9")
                  NANOSERVO_ARMV7M_LAST_C_TERM("r6", "r7", "{r4, r11, r12, lr}")
                      NANOSERVO_ARMV7M_STATE_CLAMP("r8", "r9")
                          NANOSERVO_ARMV7M_STATE_CLAMP("r6", "r7")
          "strd r8, r9, [%[p], #-72]\n\t"
          "strd r6, r7, [%[p], #-64]"
          : [p] "+r"(p), [x] "+r"(x), [n] "+r"(n), "+m"(s)
          :
          : NANOSERVO_ARMV7M_CLOBBERS);
  saturations = n;
  return x;
}

// kDelta1: S2 stays 0 (section_q31.hpp, step_delta_q31_inline), so its terms are not computed.
[[gnu::always_inline]] inline std::int32_t step_delta1_armv7m(PreparedSectionQ31Armv7m*& p,
                                                              std::int32_t x,
                                                              std::uint32_t& saturations) {
  PreparedSectionQ31Armv7m& s = *p;
  std::uint32_t n = saturations;
  __asm__(NANOSERVO_ARMV7M_DELTA_HEAD NANOSERVO_ARMV7M_DELTA_OUTPUT
              NANOSERVO_ARMV7M_LAST_C_TERM("r8", "r9", "{r4, r11, r12}")
                  NANOSERVO_ARMV7M_STATE_CLAMP("r8", "r9")
          "add %[p], %[p], #24\n\t"
          "strd r8, r9, [%[p], #-72]"
      : [p] "+r"(p), [x] "+r"(x), [n] "+r"(n), "+m"(s)
      :
      : NANOSERVO_ARMV7M_CLOBBERS);
  saturations = n;
  return x;
}

#undef NANOSERVO_ARMV7M_D_TERM
#undef NANOSERVO_ARMV7M_C_TERM
#undef NANOSERVO_ARMV7M_LAST_C_TERM
#undef NANOSERVO_ARMV7M_STATE_CLAMP
#undef NANOSERVO_ARMV7M_DELTA_HEAD
#undef NANOSERVO_ARMV7M_DELTA_OUTPUT
#undef NANOSERVO_ARMV7M_CLOBBERS

// A δ section outside the narrow range: the portable kernel on the same words.
template <bool kSecondState>
[[gnu::noinline]] inline std::int32_t step_delta_fallback(PreparedSectionQ31Armv7m& s,
                                                          std::int32_t x,
                                                          std::uint32_t& saturations) {
  PreparedSectionQ31Portable p = armv7m::fallback_delta(s);
  const std::int32_t y =
      step_delta_q31_inline<Q31Rounding::kNearest, kSecondState>(p, x, saturations);
  s.w[armv7m::kDeltaW1] = armv7m::low_word(p.w1);
  s.w[armv7m::kDeltaW1 + 1] = static_cast<std::int32_t>(p.w1 >> 32);
  s.w[armv7m::kDeltaW2] = armv7m::low_word(p.w2);
  s.w[armv7m::kDeltaW2 + 1] = static_cast<std::int32_t>(p.w2 >> 32);
  return y;
}

// The kernels behind the portable kernels' interface (section_q31.hpp, "The form this target
// runs"). kSecondState = false is kDelta1 (section_q31.hpp); the run-time cascade passes true for
// both δ kinds and the kind picks the layout.
template <Q31Rounding kRounding = Q31Rounding::kNearest>
[[gnu::always_inline]] inline std::int32_t step_biquad_q31_inline(PreparedSectionQ31Armv7m& s,
                                                                  std::int32_t x,
                                                                  std::uint32_t& saturations) {
  static_assert(kRounding == Q31Rounding::kNearest, "the ARMv7-M kernels round to nearest");
  PreparedSectionQ31Armv7m* p = &s;
  return step_biquad_armv7m(p, x, saturations);
}

template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int32_t step_delta_q31_inline(PreparedSectionQ31Armv7m& s,
                                                                 std::int32_t x,
                                                                 std::uint32_t& saturations) {
  static_assert(kRounding == Q31Rounding::kNearest, "the ARMv7-M kernels round to nearest");
  const bool delta1 = !kSecondState || s.kind == SectionKind::kDelta1;
  if (!s.fast) [[unlikely]] {
    return delta1 ? step_delta_fallback<false>(s, x, saturations)
                  : step_delta_fallback<true>(s, x, saturations);
  }
  PreparedSectionQ31Armv7m* p = &s;
  return delta1 ? step_delta1_armv7m(p, x, saturations) : step_delta2_armv7m(p, x, saturations);
}

// One section of a known kind whose cascade has only fast sections (FixedCascade tests that once
// per step): the kernel alone, without the kind and range tests; p walks the cascade.
template <SectionKind kKind>
[[gnu::always_inline]] inline std::int32_t step_fast_as(PreparedSectionQ31Armv7m*& p,
                                                        std::int32_t x,
                                                        std::uint32_t& saturations) {
  if constexpr (kKind == SectionKind::kBiquad) {
    return step_biquad_armv7m(p, x, saturations);
  } else if constexpr (kKind == SectionKind::kDelta1) {
    return step_delta1_armv7m(p, x, saturations);
  } else {
    return step_delta2_armv7m(p, x, saturations);
  }
}

// The cascades' host path names these on every target (section_q31.hpp); unused here, and
// templates so that they do not exist for the compiler either.
template <SectionKind kKind, class Prepared>
requires std::same_as<Prepared, PreparedSectionQ31Armv7m>
[[gnu::always_inline]] inline std::int64_t step_chained(Prepared& s, std::int64_t x,
                                                        std::uint32_t& saturations) {
  PreparedSectionQ31Armv7m* p = &s;
  return step_fast_as<kKind>(p, static_cast<std::int32_t>(x), saturations);
}

template <class Prepared>
requires std::same_as<Prepared, PreparedSectionQ31Armv7m>
inline std::int64_t step_section_chained(Prepared& s, std::int64_t x, std::uint32_t& saturations) {
  const auto q = static_cast<std::int32_t>(x);
  return s.kind == SectionKind::kBiquad ? step_biquad_q31_inline(s, q, saturations)
                                        : step_delta_q31_inline(s, q, saturations);
}

}  // namespace nanoservo::numeric
