// SOS pairing invariants (tools/design/README.md, "Acceptance bounds").
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "nanoservo/design/realize/section_plan.hpp"
#include "test_blocks.hpp"

namespace nanoservo::design::realize {
namespace {

using testing::internal_model_like_block;
using testing::stabilizer_like_block;

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> w;
  for (int i = 0; i < n; ++i) w.push_back(lo * std::pow(hi / lo, i / (n - 1.0)));
  return w;
}

// Each root of `all` appears in exactly one section (multiset equality, exact values).
void expect_used_once(std::vector<Complex> all, const BlockPlan& plan, bool poles) {
  std::vector<Complex> used;
  for (const SectionPlan& s : plan.sections) {
    const auto& r = poles ? s.poles : s.zeros;
    used.insert(used.end(), r.begin(), r.end());
  }
  auto less = [](Complex a, Complex b) {
    return a.real() != b.real() ? a.real() < b.real() : a.imag() < b.imag();
  };
  std::sort(all.begin(), all.end(), less);
  std::sort(used.begin(), used.end(), less);
  EXPECT_EQ(all, used);
}

TEST(RealizeSectionPlan, ProductOfSectionsEqualsBlock) {
  for (const lti::ZeroPoleGain& zpk :
       {stabilizer_like_block(), internal_model_like_block(50.0, 20000.0)}) {
    const CleanZpk clean = clean_zpk(zpk, "test");
    const BlockPlan plan = plan_sections(clean, 8);
    // Both sides are products of the same factors in a different order and grouping: the
    // difference is a few ulps per factor (15 factors).
    for (double w : log_grid(1e-6, 3.14, 400)) {
      const Complex whole = evaluate(clean, w);
      const Complex sections = evaluate(plan, w);
      if (!std::isfinite(std::abs(whole))) continue;  // exactly on an internal-model pole
      EXPECT_LE(std::abs(sections - whole), 1e-12 * std::abs(whole)) << "omega " << w;
    }
  }
}

TEST(RealizeSectionPlan, EveryRootUsedOnceAndConjugatesTogether) {
  const CleanZpk clean = clean_zpk(stabilizer_like_block(), "test");
  const BlockPlan plan = plan_sections(clean, 8);
  expect_used_once(clean.poles, plan, true);
  expect_used_once(clean.zeros, plan, false);
  int delays = 0;
  for (const SectionPlan& s : plan.sections) {
    delays += s.delays;
    EXPECT_LE(s.poles.size(), 2U);
    EXPECT_LE(s.zeros.size() + static_cast<std::size_t>(s.delays), 2U);
    for (const auto* roots : {&s.poles, &s.zeros}) {
      for (Complex r : *roots) {
        if (r.imag() == 0.0) continue;
        EXPECT_EQ(roots->size(), 2U);
        EXPECT_TRUE(std::find(roots->begin(), roots->end(), std::conj(r)) != roots->end());
      }
    }
  }
  // 9 poles (one at the origin) and 6 zeros: z^-3 in total.
  EXPECT_EQ(delays, 3);
  EXPECT_EQ(clean.delay, 3);
}

TEST(RealizeSectionPlan, OrderedByDistanceToUnitCircleInternalModelLast) {
  const BlockPlan plan = plan_sections(clean_zpk(stabilizer_like_block(), "test"), 8);
  for (std::size_t i = 1; i < plan.sections.size(); ++i) {
    EXPECT_GE(unit_circle_distance(plan.sections[i - 1]), unit_circle_distance(plan.sections[i]));
  }
  // The two near-DC poles are the last section, together with the near-DC zero.
  const SectionPlan& last = plan.sections.back();
  ASSERT_EQ(last.poles.size(), 2U);
  EXPECT_LT(std::abs(1.0 - last.poles[0]), 1e-6);
  EXPECT_LT(std::abs(1.0 - last.poles[1]), 1e-6);

  const BlockPlan im = plan_sections(clean_zpk(internal_model_like_block(50.0, 2e4), "im"), 8);
  ASSERT_EQ(im.sections.size(), 2U);
  EXPECT_TRUE(im.sections.back().internal_model);
  // The resonance zeros (nearest to the circle pair) sit with the internal model.
  EXPECT_EQ(im.sections.back().zeros.size(), 2U);
  EXPECT_NE(im.sections.back().zeros[0].imag(), 0.0);
}

TEST(RealizeSectionPlan, SplitKeepsTheProduct) {
  const CleanZpk clean = clean_zpk(stabilizer_like_block(), "test");
  BlockPlan plan = plan_sections(clean, 8);
  const BlockPlan before = plan;
  split_section(plan, plan.sections.size() - 1);
  EXPECT_EQ(plan.sections.size(), before.sections.size() + 1);
  for (double w : log_grid(1e-6, 3.14, 100)) {
    EXPECT_LE(std::abs(evaluate(plan, w) - evaluate(before, w)),
              1e-12 * std::abs(evaluate(before, w)));
  }
}

TEST(RealizeSectionPlan, RejectsBadModels) {
  lti::ZeroPoleGain z = stabilizer_like_block();
  z.poles.push_back(Complex(1.001, 0.0));
  EXPECT_THROW(clean_zpk(z, "k"), std::invalid_argument);
  z = stabilizer_like_block();
  z.poles.push_back(Complex(0.5, 0.1));  // no conjugate
  EXPECT_THROW(clean_zpk(z, "k"), std::invalid_argument);
  z = stabilizer_like_block();
  z.zeros.insert(z.zeros.end(), 5, Complex(0.1, 0.0));  // improper
  EXPECT_THROW(clean_zpk(z, "k"), std::invalid_argument);
  z = stabilizer_like_block();
  for (int i = 0; i < 8; ++i) z.poles.push_back(Complex(0.1 * i - 0.35, 0.0));
  EXPECT_THROW(plan_sections(clean_zpk(z, "k"), 8), std::invalid_argument);
}

// The limit is the argument, exactly: a block of 2n real poles is n sections, one more pole is
// n + 1 (realize passes the firmware's kMaxSections; test
// RealizeController.RefusesABlockBeyondTheFirmwaresSections).
TEST(RealizeSectionPlan, FillsExactlyTheSectionsItIsGiven) {
  constexpr int kSections = 16;
  lti::ZeroPoleGain z;
  z.gain = 1.0;
  z.sample_time = 5e-5;
  for (int i = 0; i < 2 * kSections; ++i) z.poles.push_back(Complex(0.02 * i - 0.3, 0.0));
  EXPECT_EQ(plan_sections(clean_zpk(z, "k"), kSections).sections.size(), std::size_t{kSections});
  z.poles.push_back(Complex(0.45, 0.0));
  EXPECT_THROW(plan_sections(clean_zpk(z, "k"), kSections), std::invalid_argument);
}

}  // namespace
}  // namespace nanoservo::design::realize
