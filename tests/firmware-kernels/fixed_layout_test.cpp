// TrackingController built for a compile-time layout (unrolled FixedCascade blocks) against the
// run-time cascades: bit-identical signals every sample, in every mode, saturated or not; and a
// configure() with coefficients of another layout is rejected without changing anything.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/testing/bench_controllers.hpp"
#include "nanoservo/testing/determinism_scenario.hpp"

namespace nanoservo {
namespace {

// Stand-in of the paper design's shape: K = 2 biquads + 2 δ1, internal model δ2, θ1, θ2, θ2 W-P
// biquads, so every kind-specific kernel runs.
template <class Section>
constexpr ControllerCoefficients<Section> kShape = bench::detail::stand_in<Section>();
template <class Section>
constexpr ControllerLayout kShapeLayout = controller_layout_of(kShape<Section>);

template <class Sample>
bool same_bits(const LoopSignals<Sample>& a, const LoopSignals<Sample>& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// First-order plant pole 0.99, gain 0.5 µm/V per sample; reference a triangle that drives
// u past σ2 and back.
template <class Format, class A, class B>
void expect_identical_runs(A& any, B& fixed, AntiwindupMode mode, float amplitude,
                           std::uint32_t& saturated_steps) {
  any.set_mode(mode);
  fixed.set_mode(mode);
  using Sample = typename Format::Sample;
  float y = 0.0F;
  for (int n = 0; n < 6000; ++n) {
    const int phase = n % 1200;
    const float r = amplitude * static_cast<float>(phase < 600 ? phase : 1200 - phase) / 600.0F;
    Sample rs{};
    Sample ys{};
    if constexpr (std::same_as<Format, F32>) {
      rs = r;
      ys = y;
    } else {
      rs = static_cast<std::int32_t>(r / 128.0F * 2147483648.0F);
      ys = static_cast<std::int32_t>(y / 128.0F * 2147483648.0F);
    }
    const Sample ua = any.step(rs, ys);
    const Sample ub = fixed.step(rs, ys);
    ASSERT_EQ(std::memcmp(&ua, &ub, sizeof ua), 0) << "sample " << n;
    ASSERT_TRUE(same_bits(any.signals(), fixed.signals())) << "sample " << n;
    const float u = std::same_as<Format, F32> ? static_cast<float>(ua)
                                              : static_cast<float>(ua) / 2147483648.0F * 32.0F;
    y = 0.99F * y + 0.005F * u;
    saturated_steps += any.signals().u_tilde != Sample{} ? 1U : 0U;
  }
  EXPECT_EQ(any.saturation_count(), fixed.saturation_count());
  EXPECT_EQ(any.error_clip_count(), fixed.error_clip_count());
  EXPECT_EQ(any.nonfinite(), fixed.nonfinite());
}

template <class Format>
void check_shape() {
  using Section = typename numeric::FormatTraits<Format>::Section;
  static TrackingController<Format> any;
  static TrackingController<Format, kShapeLayout<Section>> fixed;
  ASSERT_EQ(any.configure(kShape<Section>), ConfigureStatus::kOk);
  ASSERT_EQ(fixed.configure(kShape<Section>), ConfigureStatus::kOk);
  std::uint32_t saturated_steps = 0;
  for (const AntiwindupMode mode :
       {AntiwindupMode::kRobust, AntiwindupMode::kWestonPostlethwaite, AntiwindupMode::kNone}) {
    expect_identical_runs<Format>(any, fixed, mode, 60.0F, saturated_steps);
  }
  EXPECT_GT(saturated_steps, 1000U);  // the comparison covered saturated samples
}

TEST(FixedLayout, F32BitIdenticalToRunTimeCascades) {
  check_shape<F32>();
}
TEST(FixedLayout, Q31BitIdenticalToRunTimeCascades) {
  check_shape<Q31>();
}

TEST(FixedLayout, DeterminismScenarioHashesEqual) {
  using namespace determinism;
  EXPECT_EQ(run_f32_scenario<kScenarioLayoutF32>().hash, run_f32_scenario().hash);
  EXPECT_EQ(run_q31_scenario<kScenarioLayoutQ31>().hash, run_q31_scenario().hash);
}

TEST(FixedLayout, RejectsOtherLayoutAndKeepsTheActiveOne) {
  static TrackingController<F32, kShapeLayout<SectionF32>> c;
  ASSERT_EQ(c.configure(kShape<SectionF32>), ConfigureStatus::kOk);
  for (int n = 0; n < 10; ++n) (void)c.step(1.0F, 0.0F);
  const LoopSignals<float> before = c.signals();

  ControllerF32 other = kShape<SectionF32>;
  other.k.section_count = 3;  // one section fewer in K
  EXPECT_EQ(c.configure(other), ConfigureStatus::kBadK);
  other = kShape<SectionF32>;
  other.internal_model.sections[0].kind = SectionKind::kBiquad;  // kind differs
  EXPECT_EQ(c.configure(other), ConfigureStatus::kBadInternalModel);
  other = kShape<SectionF32>;
  other.theta2_wp.section_count = 3;
  other.theta2_wp.sections[2] = other.theta2_wp.sections[1];
  EXPECT_EQ(c.configure(other), ConfigureStatus::kBadTheta2Wp);
  // A valid design of another shape is fine for the run-time controller.
  static TrackingController<F32> any;
  EXPECT_EQ(any.configure(other), ConfigureStatus::kOk);

  EXPECT_TRUE(same_bits(before, c.signals()));  // nothing changed
  static TrackingController<F32, kShapeLayout<SectionF32>> reference;
  ASSERT_EQ(reference.configure(kShape<SectionF32>), ConfigureStatus::kOk);
  for (int n = 0; n < 10; ++n) (void)reference.step(1.0F, 0.0F);
  EXPECT_EQ(c.step(0.5F, 0.1F), reference.step(0.5F, 0.1F));  // the state survived
  EXPECT_TRUE(same_bits(reference.signals(), c.signals()));
}

}  // namespace
}  // namespace nanoservo
