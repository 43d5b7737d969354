// Structure choice after quantization (tools/design/README.md, "Word length"): near-DC poles, the
// internal model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "nanoservo/design/realize/structure.hpp"

namespace nanoservo::design::realize {
namespace {

constexpr double kF32Unit = 0x1p-24;  // relative rounding of a float32 coefficient
constexpr double kQ31Unit = 0x1p-31;  // relative rounding of a normalized Q31 mantissa

SectionPlan real_pair(double eps1, double eps2) {
  SectionPlan s;
  s.poles = {Complex(1.0 - eps1, 0.0), Complex(1.0 - eps2, 0.0)};
  s.zeros = {Complex(-1.0, 0.0), Complex(-1.0, 0.0)};
  s.gain = 1e-7;
  return s;
}

TEST(RealizeStructure, NearDcPairIsNeverOneBiquad) {
  const SectionPlan s = real_pair(5e-7, 2.5e-7);
  for (SectionKind k : candidate_structures(s)) EXPECT_NE(k, SectionKind::kBiquad);
  for (Format f : {Format::kF32, Format::kQ31}) {
    EXPECT_EQ(choose_structure(s, f, {}).kind, SectionKind::kDelta2) << format_name(f);
    // The measurement agrees with the rule: as a biquad the pair is lost.
    const SectionChoice biquad = evaluate_structure(s, SectionKind::kBiquad, f, {});
    EXPECT_GT(biquad.pole_error, 1e-2) << format_name(f);
  }
  // In float32 the biquad root lands outside the unit circle.
  const SectionChoice f32 = evaluate_structure(s, SectionKind::kBiquad, Format::kF32, {});
  double radius = 0.0;
  for (Complex p : section_poles(f32.realized)) radius = std::max(radius, std::abs(p));
  EXPECT_GT(radius, 1.0);
}

TEST(RealizeStructure, DeltaSectionsHoldPolesAtOneMinus5e7) {
  // First order: c0 = 5e-7 is stored with its own exponent, so ln p̂ has the coefficient's
  // relative rounding error (plus ε/2 of curvature, far below it).
  SectionPlan first;
  first.poles = {Complex(1.0 - 5e-7, 0.0)};
  first.zeros = {Complex(-1.0, 0.0)};
  first.gain = 0.25;
  for (Format f : {Format::kF32, Format::kQ31}) {
    const double unit = f == Format::kF32 ? kF32Unit : kQ31Unit;
    const SectionChoice c = evaluate_structure(first, SectionKind::kDelta1, f, {});
    ASSERT_TRUE(c.failure.empty() || c.meets) << c.failure;
    EXPECT_LE(c.pole_error, 1.01 * unit) << format_name(f);
    EXPECT_EQ(choose_structure(first, f, {}).kind,
              f == Format::kF32 ? SectionKind::kDelta1 : SectionKind::kDelta1);
  }
  // A first-order direct form keeps 1 − p only to the absolute resolution of a1 near −1:
  // float32 2^-24 absolute → ~6 % of 5e-7, Q31 2^-31 → ~0.05 %.
  const SectionChoice df_f32 = evaluate_structure(first, SectionKind::kBiquad, Format::kF32, {});
  EXPECT_GT(df_f32.pole_error, 1e-2);
  const SectionChoice df_q31 = evaluate_structure(first, SectionKind::kBiquad, Format::kQ31, {});
  EXPECT_GT(df_q31.pole_error, 1e-4);
  EXPECT_LT(df_q31.pole_error, 1e-3);

  // Second order, ε1 = 5e-7, ε2 = 2.5e-7: c1 = ε1 + ε2, c0 = ε1 ε2. A relative rounding u of c1
  // and c0 moves a root by at most u (ε1 ε2 + ε_i (ε1 + ε2)) / (ε_i |ε1 − ε2|), i.e. relative
  // error <= u (ε1 + ε2 + ε_other)/|ε1 − ε2| = 4u here.
  const SectionPlan pair = real_pair(5e-7, 2.5e-7);
  for (Format f : {Format::kF32, Format::kQ31}) {
    const double unit = f == Format::kF32 ? kF32Unit : kQ31Unit;
    const SectionChoice c = evaluate_structure(pair, SectionKind::kDelta2, f, {});
    EXPECT_LE(c.pole_error, 4.0 * unit) << format_name(f);
    EXPECT_GT(c.pole_error, 0.0);  // it is quantized, not bypassed
  }
}

double im_frequency_error_hz(double f0, double fs, Format f) {
  SectionPlan s;
  const double theta = 2.0 * std::numbers::pi * f0 / fs;
  s.poles = {std::polar(1.0, theta), std::polar(1.0, -theta)};
  s.internal_model = true;
  s.zeros = {std::polar(0.985, 0.132), std::polar(0.985, -0.132)};
  const SectionChoice c = choose_structure(s, f, {});
  EXPECT_EQ(c.kind, SectionKind::kDelta2);
  EXPECT_EQ(c.realized.c[3], c.realized.c[4]) << "c1 = c0 exactly";
  return delta2_unit_circle_frequency_hz(c.realized.c[4], fs) - f0;
}

TEST(RealizeStructure, InternalModelFrequencyWithinTargets) {
  for (double f0 : {5.0, 50.0}) {
    const double e32 = im_frequency_error_hz(f0, 2e4, Format::kF32);
    const double e31 = im_frequency_error_hz(f0, 2e4, Format::kQ31);
    // f ∝ √c0: relative frequency error is half the coefficient's, plus the double-precision
    // evaluation (1e-15 relative).
    EXPECT_LE(std::abs(e32), f0 * (0.5 * kF32Unit + 1e-14)) << f0;
    EXPECT_LE(std::abs(e31), f0 * (0.5 * kQ31Unit + 1e-14)) << f0;
    EXPECT_LE(std::abs(e32), 1e-3);  // target, f32: 1 mHz
    EXPECT_LE(std::abs(e31), 1e-4);  // target, Q31: 0.1 mHz
    std::printf("IM %g Hz at 20 kHz: f32 error %.3e mHz, q31 error %.3e mHz\n", f0, e32 * 1e3,
                e31 * 1e3);
  }
}

TEST(RealizeStructure, InternalModelAsBiquadWouldMissTheTarget) {
  // A float32 biquad with a2 = 1, a1 = −2cos ω0T realizes 50.0029 Hz.
  SectionPlan s;
  const double theta = 2.0 * std::numbers::pi * 50.0 / 2e4;
  s.poles = {std::polar(1.0, theta), std::polar(1.0, -theta)};
  const SectionChoice c = evaluate_structure(s, SectionKind::kBiquad, Format::kF32, {});
  const double realized = std::acos(-0.5 * c.realized.c[3]) * 2e4 / (2.0 * std::numbers::pi);
  EXPECT_GT(std::abs(realized - 50.0), 1e-3);
}

// One pole at z = 1 − 2e-7 (K's integrator-like pole at 50 kHz after a near-DC pair was split)
// with a complex zero pair near 52 Hz, as the design grid's H∞ K at 50 Hz / 50 kHz has it.
SectionPlan near_dc_pole_with_zero_pair(double gain) {
  SectionPlan s;
  s.poles = {Complex(1.0 - 2e-7, 0.0)};
  s.zeros = {Complex(0.9984568, 0.0064792), Complex(0.9984568, -0.0064792)};
  s.gain = gain;
  return s;
}

TEST(RealizeStructure, DirectFormFailureFallsBackToADeltaSection) {
  const SectionPlan s = near_dc_pole_with_zero_pair(1.0);
  // Direct form Q31: b1 ≈ −2 needs postShift 1, so a1 ≈ −1 has an absolute step of 2^-30 and
  // 1 − p = 2e-7 keeps at best (2^-31 / 2e-7) ≈ 2e-3 relative: worse than the 1e-4 bound unless
  // the rounding happens to land close.
  const SectionChoice biquad = evaluate_structure(s, SectionKind::kBiquad, Format::kQ31, {});
  ASSERT_FALSE(biquad.meets) << biquad.pole_error;
  EXPECT_GT(biquad.pole_error, StructureTolerance{}.pole);
  EXPECT_LE(biquad.pole_error, 0x1p-31 / 2e-7 * 1.01);
  // The δ2 section stores c0 = ε and c1 = 1 + ε with their own exponents: the small root
  // −c0/c1 carries at most the two coefficients' relative rounding, 2 · 2^-31.
  const SectionChoice chosen = choose_structure(s, Format::kQ31, {});
  EXPECT_TRUE(chosen.meets) << chosen.failure;
  EXPECT_EQ(chosen.kind, SectionKind::kDelta2);
  EXPECT_LE(chosen.pole_error, 2.0 * kQ31Unit * 1.01);
  EXPECT_LE(chosen.zero_error, StructureTolerance{}.zero);
}

TEST(RealizeStructure, SectionNoStructureHoldsIsRefusedWithTheReason) {
  // Normalized gain 4: d2 = 4 is outside the δ formats (|c| < 4), and the biquad needs
  // postShift 3 (b0 = 4), leaving 1 − p only 2^-29 / 2e-7 ≈ 1 % (> 1e-4).
  const SectionPlan s = near_dc_pole_with_zero_pair(4.0);
  const SectionChoice c = choose_structure(s, Format::kQ31, {});
  EXPECT_FALSE(c.meets);
  EXPECT_EQ(c.q31.kind, SectionKind::kBiquad);  // the most accurate candidate is kept
  EXPECT_EQ(c.q31.exponent[0], 3);
  EXPECT_GT(c.pole_error, StructureTolerance{}.pole);
  EXPECT_NE(c.failure.find("no structure holds the section"), std::string::npos) << c.failure;
  EXPECT_NE(c.failure.find("|1-p| 2e-07"), std::string::npos) << c.failure;
  EXPECT_NE(c.failure.find("gain 4"), std::string::npos) << c.failure;
  EXPECT_NE(c.failure.find("biquad in q31: realized pole error"), std::string::npos) << c.failure;
  EXPECT_NE(c.failure.find("delta2 in q31: coefficient out of the format's range"),
            std::string::npos)
      << c.failure;
  // float32 has no range limit: the same section is a δ2 section there.
  EXPECT_TRUE(choose_structure(s, Format::kF32, {}).meets);
}

// A full block (robust mode with the harmonic weight: K of order 16, eight sections) whose
// double pole at 1 − 5e-7 cannot be split: float32 keeps a double root to only √(2^-24) ≈
// 2.4e-4 of its distance to 1 in any second-order section. pair_apart gives each near-DC pole
// the block's far real pole as partner; then both sections hold their roots in both formats.
TEST(RealizeStructure, DoubleNearDcPoleIsPairedApartWhenNoSectionIsFree) {
  SectionPlan front;
  front.poles = {Complex(-0.4552, 0.0), Complex(-0.3826, 0.0)};
  front.zeros = {Complex(-1.0, 0.0), Complex(0.96489, 0.0)};
  front.gain = 1.5;  // normalized (node scaling keeps δ coefficients below 4)
  SectionPlan near_dc;
  near_dc.poles = {Complex(1.0 - 5.003e-7, 0.0), Complex(1.0 - 5.003e-7, 0.0)};
  near_dc.zeros = {Complex(0.99622, 0.0161), Complex(0.99622, -0.0161)};
  BlockPlan plan;
  plan.sections = {front, near_dc};
  const SectionChoice together = choose_structure(near_dc, Format::kF32, {});
  EXPECT_FALSE(together.meets);
  EXPECT_GT(together.pole_error, StructureTolerance{}.pole);
  EXPECT_LT(together.pole_error, 4.0 * std::sqrt(kF32Unit));

  ASSERT_TRUE(pair_apart(plan, 1));
  ASSERT_EQ(plan.sections.size(), 2u);
  double gain = 1.0;
  for (const SectionPlan& s : plan.sections) {
    ASSERT_EQ(s.poles.size(), 2u);
    // One pole within 1e-6 of z = 1 and one farther than 1 from it, in every section.
    const double d0 = std::abs(1.0 - s.poles[0]);
    const double d1 = std::abs(1.0 - s.poles[1]);
    EXPECT_LT(std::min(d0, d1), 1e-6);
    EXPECT_GT(std::max(d0, d1), 1.0);
    gain *= s.gain;
    for (Format f : {Format::kF32, Format::kQ31}) {
      const SectionChoice c = choose_structure(s, f, {});
      EXPECT_TRUE(c.meets) << format_name(f) << ": " << c.failure;
    }
  }
  EXPECT_EQ(plan.sections.front().gain, 1.5);  // the block gain stays in front
  EXPECT_EQ(gain, 1.5);
  // Same block: the product of the sections is unchanged (only the grouping moved).
  BlockPlan before;
  before.sections = {front, near_dc};
  for (double w : {1e-7, 1e-4, 0.01, 0.3, 3.0}) {
    EXPECT_NEAR(std::abs(evaluate(plan, w) / evaluate(before, w) - 1.0), 0.0, 1e-12) << w;
  }
  // No real partner: the plan is left alone.
  BlockPlan alone;
  alone.sections = {near_dc};
  EXPECT_FALSE(pair_apart(alone, 0));
  EXPECT_EQ(alone.sections[0].poles, near_dc.poles);
}

// A delayed section in δ form: g z^-1 / (1 − p z^-1) = g / (δ + 1 − p), so d1 = 0, d0 = g,
// c0 = 1 − p; and g z^-2 / ((1 − p z^-1)(1 − p̄ z^-1)) has d2 = d1 = 0. The numerator of a
// delayed section has fewer coefficients than the form (its degree is the order less the
// delays); they were read past its end (the host-debug preset's AddressSanitizer stops the
// header generation on it).
TEST(RealizeStructure, DelayedDeltaSectionsHaveZeroLeadingNumeratorCoefficients) {
  SectionPlan first{{Complex(0.9, 0.0)}, {}, 1, 2.5, false};
  const auto d1 = section_coefficients(first, SectionKind::kDelta1);
  EXPECT_EQ(d1.c[0], 0.0);
  EXPECT_DOUBLE_EQ(d1.c[1], 2.5);
  EXPECT_NEAR(d1.c[2], 0.1, 1e-15);

  const Complex p(0.95, 0.1);
  SectionPlan second{{p, std::conj(p)}, {}, 2, 1.5, false};
  const auto d2 = section_coefficients(second, SectionKind::kDelta2);
  EXPECT_EQ(d2.c[0], 0.0);
  EXPECT_EQ(d2.c[1], 0.0);
  EXPECT_DOUBLE_EQ(d2.c[2], 1.5);
}

}  // namespace
}  // namespace nanoservo::design::realize
