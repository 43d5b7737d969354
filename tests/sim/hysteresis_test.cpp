// Open-loop hysteresis of the stage presets, measured through the simulated plant with a
// quasi-static 1 Hz full-stroke drive (paper 6 % +- 0.5 %, stress 12 % +- 1 %;
// tools/design/README.md, "Acceptance bounds").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "nanoservo/sim/bouc_wen.hpp"
#include "nanoservo/sim/loop_width.hpp"

namespace nanoservo::sim {
namespace {

TEST(Hysteresis, PaperPresetLoopWidth) {
  const LoopWidthMeasurement m = measure_open_loop_width("paper");
  std::printf("paper: width %.3f %%, output %.3f..%.3f um, compensation %.4f\n",
              100.0 * m.width_fraction, 1e6 * m.output_min_m, 1e6 * m.output_max_m,
              m.gain_compensation);
  RecordProperty("width_percent", std::to_string(100.0 * m.width_fraction));
  EXPECT_NEAR(m.width_fraction, 0.06, 0.005);
  // The calibration maps the full-stroke drive onto the 0-100 um stroke; the 1 Hz dynamics
  // change that by well under 0.1 um.
  EXPECT_NEAR(m.output_min_m, 0.0, 0.1e-6);
  EXPECT_NEAR(m.output_max_m, 100.0e-6, 0.1e-6);
}

TEST(Hysteresis, StressPresetLoopWidth) {
  const LoopWidthMeasurement m = measure_open_loop_width("stress");
  std::printf("stress: width %.3f %%, compensation %.4f\n", 100.0 * m.width_fraction,
              m.gain_compensation);
  RecordProperty("width_percent", std::to_string(100.0 * m.width_fraction));
  EXPECT_NEAR(m.width_fraction, 0.12, 0.01);
}

// The branches report.md plots (stage-hysteresis.png): every 10th sample of the measured
// period, the drive rising on one and falling on the other, spanning the stroke, the descending
// branch above the ascending one (h lags the drive).
TEST(Hysteresis, PlottedBranchesSpanTheLoop) {
  const LoopWidthMeasurement m = measure_open_loop_width("paper");
  ASSERT_EQ(m.ascending_drive_v.size(), m.ascending_output_m.size());
  ASSERT_EQ(m.descending_drive_v.size(), m.descending_output_m.size());
  // 10 000 samples per half period of 1 Hz at 20 kHz, less the one-sample shift, every 10th.
  EXPECT_EQ(m.ascending_drive_v.size(), 1000U);
  EXPECT_EQ(m.descending_drive_v.size(), 1000U);
  EXPECT_TRUE(std::is_sorted(m.ascending_drive_v.begin(), m.ascending_drive_v.end()));
  EXPECT_TRUE(std::is_sorted(m.descending_drive_v.rbegin(), m.descending_drive_v.rend()));
  const auto [lo, hi] =
      std::minmax_element(m.ascending_output_m.begin(), m.ascending_output_m.end());
  EXPECT_NEAR(*lo, m.output_min_m, 0.1e-6);
  EXPECT_NEAR(*hi, m.output_max_m, 0.3e-6);  // the crest falls between plotted samples
  // Mid-drive the descending branch lies above the ascending one by about the loop width.
  const std::size_t mid = m.ascending_drive_v.size() / 2;
  const double rising = m.ascending_output_m[mid];
  const double falling = m.descending_output_m[m.descending_drive_v.size() - 1 - mid];
  EXPECT_GT(falling - rising, 0.5 * m.width_fraction * (m.output_max_m - m.output_min_m));
}

TEST(Hysteresis, LinearStageHasOnlyItsPhaseLag) {
  // At 1 Hz the electrical pole (801 Hz) and the mode (421 Hz, zeta 0.147) lag by about
  // 0.1 degree in total, an ellipse about 0.2 % wide.
  const LoopWidthMeasurement m = measure_open_loop_width("linear");
  EXPECT_LT(m.width_fraction, 0.003);
  EXPECT_GT(m.width_fraction, 0.0005);
}

TEST(Hysteresis, RateIndependentAndSplitInvariant) {
  BoucWenParameters p{};
  p.enabled = true;
  p.a = 0.3;
  p.b = 0.12;
  p.gamma = 0.12;
  BoucWen one(p), many(p);
  one.advance(2.0);  // one exact solution (BW-1), split where h crosses zero
  for (int i = 0; i < 2000; ++i) many.advance(0.001);
  // No step-size error: the two differ by the rounding of 2000 updates (~1e-16 V each).
  EXPECT_NEAR(one.h(), many.h(), 1e-12);
  // Going back and forth over the same path returns to a point on the same loop: a full cycle
  // of a settled loop is periodic.
  BoucWen loop(p);
  for (int c = 0; c < 30; ++c) {
    loop.advance(5.0);
    loop.advance(-5.0);
  }
  const double h_before = loop.h();
  loop.advance(5.0);
  loop.advance(-5.0);
  EXPECT_NEAR(loop.h(), h_before, 1e-9);
}

}  // namespace
}  // namespace nanoservo::sim
