// Open-loop hysteresis of the stage presets, measured through the simulated plant with a
// quasi-static 1 Hz full-stroke drive (issue 5: paper 6 % +- 0.5 %, stress 12 % +- 1 %).
#include <gtest/gtest.h>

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
