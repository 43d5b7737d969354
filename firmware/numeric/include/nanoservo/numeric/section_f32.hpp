#pragma once
// float32 section kernel: one recursion that realizes all three SectionKinds, run as two code
// paths selected by the section kind (coefficients only, never data).
//
// Difference equations (x input, y output, s1 s2 state, r1 the rounding residue of s1, all
// float32, evaluated in exactly this order with round-to-nearest and no contraction,
// -ffp-contract=off):
//
//   y      = p0*x + s1
//   t      = ((s2 + p1*x) - q1*y) + r1
//   s1'    = g*s1 + t
//   r1'    = t - (s1' - g*s1)                  (Fast2Sum: the part of t that s1' dropped)
//   s2'    = (g*s2 + p2*x) - q2*y
//
//   kBiquad  g = 0, p = {b0, b1, b2}, q = {a1, a2}: transposed direct form II,
//            s1' = (s2 + b1 x) - a1 y, s2' = b2 x - a2 y (arm_biquad_cascade_df2T_f32). g*s1 is
//            an exact zero, so s1' = t and r1' = 0 exactly: the residue costs nothing here.
//   kDelta2  g = 1, p = {d2, d1, d0}, q = {c1, c0}: the δ-operator observer form
//            y = d2 x + s1, δs1 = s2 + d1 x - c1 y, δs2 = d0 x - c0 y (δ = z - 1), whose
//            transfer function is (d2 δ² + d1 δ + d0) / (δ² + c1 δ + c0) exactly in the
//            coefficients. The poles depend on c1, c0 only (for c1 = c0 = 2 - 2cos ω0T they are on
//            the unit circle at exactly the frequency of the stored c0).
//   kDelta1  g = 1, p = {d1, d0, 0}, q = {c0, 0}: y = d1 x + s1, δs1 = d0 x - c0 y; s2 stays an
//            exact zero.
//
// Why r1: for a pole at 1 - c0 with c0 ~ 5e-7 the increment t is ~c0 |s1|, far below half an
// ulp of s1 for slowly varying inputs, and plain float32 drops a correlated ~5% of every
// increment (a 1% step-response error at 1 - 5e-7). Carrying the dropped part in r1 makes
// s1 + r1 exact up to the rounding of t whenever |s1| >= |t|, the Fast2Sum condition that δ
// states near z = 1 meet by construction.
//
// State and coefficient layout: PreparedSectionF32 holds {p0, p1, p2, q1, q2, s1, s2, r1} and
// the flag g = 1 (δ kinds) contiguously; the kernel runs g as two code paths (the biquad one
// skips the exact-zero operations: r1 stays 0, (0 + s2) is s2), so results are bit-identical to
// the uniform recursion and a kBiquad costs what arm_biquad_cascade_df2T_f32 costs.
//
// Overflow rules: none in the kernel. An overflow to ±inf or a NaN propagates to y within two
// samples; the controller checks its cascade outputs once per step (nonfinite flag).
//
// Error bound (Higham's standard model, u = 2^-24, gamma_k = k u / (1 - k u)). Per sample the
// errors entering y, s1 + r1 and s2 are at most
//   eps_y = gamma_2 (|p0 x| + |s1|) + |r1|          (y reads s1 without its residue)
//   eps_1 = gamma_4 (|s2| + |p1 x| + |q1 y| + |r1|) (+ 2u |g s1| on a sample where the
//                                                    Fast2Sum condition |g s1| >= |t| fails)
//   eps_2 = gamma_3 (|g s2| + |p2 x| + |q2 y|)
// and with h_y, h_1, h_2 the impulse responses from an error injected into y, s1, s2 to the
// output, over N samples
//   |y[n] - y_exact[n]| <= sum_j ||h_j||_1,N * max_n eps_j[n].
// tests/firmware-kernels/kernel_accuracy_test.cpp evaluates this bound and the measured error.
#include <array>

#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo::numeric {

struct PreparedSectionF32 {
  float p0 = 0.0F;
  float p1 = 0.0F;
  float p2 = 0.0F;
  float q1 = 0.0F;
  float q2 = 0.0F;
  float s1 = 0.0F;
  float s2 = 0.0F;
  float r1 = 0.0F;
  bool delta = false;  // g = 1 (δ kinds) or g = 0 (kBiquad)
};

constexpr PreparedSectionF32 prepare(const SectionF32& s) {
  PreparedSectionF32 p;
  const auto& c = s.c;
  switch (s.kind) {
    case SectionKind::kBiquad:
      p = {c[0], c[1], c[2], c[3], c[4], 0.0F, 0.0F, 0.0F, false};
      break;
    case SectionKind::kDelta1:
      p = {c[0], c[1], 0.0F, c[2], 0.0F, 0.0F, 0.0F, 0.0F, true};
      break;
    case SectionKind::kDelta2:
      p = {c[0], c[1], c[2], c[3], c[4], 0.0F, 0.0F, 0.0F, true};
      break;
  }
  return p;
}

// The zero state, as after prepare.
constexpr void clear_state(PreparedSectionF32& s) {
  s.s1 = 0.0F;
  s.s2 = 0.0F;
  s.r1 = 0.0F;
}

// The two values of g as two code paths, selected by the section kind (a coefficient, never
// data). Each path performs exactly the operations of the uniform recursion above with its g
// substituted (g*s = 0 or s exactly), so the results are bit-identical to it; the biquad path
// just skips the operations that are exact zeros.
inline float step_section(PreparedSectionF32& s, float x) {
  const float y = s.p0 * x + s.s1;
  if (__builtin_expect(s.delta, false)) {  // biquads are the common kind: fall through
    const float t = ((s.s2 + s.p1 * x) - s.q1 * y) + s.r1;
    const float s1 = s.s1 + t;
    s.r1 = t - (s1 - s.s1);
    s.s2 = (s.s2 + s.p2 * x) - s.q2 * y;
    s.s1 = s1;
  } else {
    s.s1 = (s.s2 + s.p1 * x) - s.q1 * y;
    s.s2 = s.p2 * x - s.q2 * y;
  }
  return y;
}

// The kBiquad recursion as written above: the reference of the ARMv7E-M form below.
[[gnu::always_inline]] inline float step_biquad_f32_reference(PreparedSectionF32& s, float x) {
  const float y = s.p0 * x + s.s1;
  s.s1 = (s.s2 + s.p1 * x) - s.q1 * y;
  s.s2 = s.p2 * x - s.q2 * y;
  return y;
}

#if defined(__ARM_ARCH_7EM__) && defined(__ARM_FP) && (__ARM_FP & 4)
#define NANOSERVO_ARMV7EM_F32_BIQUAD 1
// Cortex-M4F: the same nine operations on the same operands in the same order, so the same
// roundings (only which of two NaN operands propagates may differ, which the C++ form does not
// fix either: GCC may swap a commutative operation's operands), with one VLDM for the five
// coefficients and the two states instead of seven VLDRs; GCC keeps a VLDR per field. No
// multiply-accumulate: the contract keeps separate roundings, and VMLA's addend order differs.
// hal/boards/mps2/tests (target.section_kernels) compares it with step_biquad_f32_reference.
[[gnu::always_inline]] inline float step_biquad_f32_armv7em(PreparedSectionF32& s, float x) {
  float y;
  __asm__(
      "vldm %[p], {s8-s14}\n\t"  // p0 p1 p2 q1 q2 s1 s2
      "vmul.f32 s15, s8, %[x]\n\t"
      "vadd.f32 %[y], s15, s13\n\t"  // y = p0 x + s1
      "vmul.f32 s15, s9, %[x]\n\t"
      "vadd.f32 s13, s14, s15\n\t"
      "vmul.f32 s15, s11, %[y]\n\t"
      "vsub.f32 s13, s13, s15\n\t"  // s1 = (s2 + p1 x) - q1 y
      "vmul.f32 s14, s10, %[x]\n\t"
      "vmul.f32 s15, s12, %[y]\n\t"
      "vsub.f32 s14, s14, s15\n\t"  // s2 = p2 x - q2 y
      "vstr s13, [%[p], #20]\n\t"
      "vstr s14, [%[p], #24]"
      : [y] "=&t"(y), "+m"(s)
      : [p] "r"(&s), [x] "t"(x)
      : "s8", "s9", "s10", "s11", "s12", "s13", "s14", "s15");
  return y;
}
#else
#define NANOSERVO_ARMV7EM_F32_BIQUAD 0
#endif

// The same recursion with the kind known at compile time (FixedCascade): one straight-line
// path per kind, bit-identical to step_section. kDelta1 also drops the s2 update: s2 stays an
// exact +0 there for finite inputs ((+0 + 0*x) - 0*y = +0), and s2 + p1*x is kept as
// 0.0F + p1*x, which is not folded (it maps -0 to +0), so even signed zeros agree.
template <SectionKind kKind>
[[gnu::always_inline]] inline float step_section_as(PreparedSectionF32& s, float x) {
  if constexpr (kKind == SectionKind::kBiquad) {
#if NANOSERVO_ARMV7EM_F32_BIQUAD
    return step_biquad_f32_armv7em(s, x);
#else
    return step_biquad_f32_reference(s, x);
#endif
  } else {
    const float y = s.p0 * x + s.s1;
    if constexpr (kKind == SectionKind::kDelta1) {
      const float t = ((0.0F + s.p1 * x) - s.q1 * y) + s.r1;
      const float s1 = s.s1 + t;
      s.r1 = t - (s1 - s.s1);
      s.s1 = s1;
    } else {
      const float t = ((s.s2 + s.p1 * x) - s.q1 * y) + s.r1;
      const float s1 = s.s1 + t;
      s.r1 = t - (s1 - s.s1);
      s.s2 = (s.s2 + s.p2 * x) - s.q2 * y;
      s.s1 = s1;
    }
    return y;
  }
}

}  // namespace nanoservo::numeric
