// Pinned.*: the figures of README.md's design table for the four shipped design files, held
// to tests/testing/include/nanoservo/testing/pinned_figures.hpp (which says how to update them).
// The acceptance bounds are in pipeline_test.cpp; these catch a change of a few per cent that those
// let through.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "nanoservo/design/model/pipeline.hpp"
#include "nanoservo/testing/pinned_figures.hpp"

namespace nanoservo::design::model {
namespace {

void expect_relative(double measured, double expected, const char* what) {
  EXPECT_NEAR(measured, expected, pinned::kRelative * std::abs(expected)) << what;
}

void expect_pinned(const pinned::LoopFigures& expected, const char* name) {
  const DesignResult r = run_design(
      parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + expected.design_file));
  const double load_g = 1e3 * r.robustness.max_stable_load_kg;
  std::printf("pinned %s = {\"%s\", %.6g, %.6g, %.6g, %.6g, %.6g, %.6g, %.6g};\n", name,
              expected.design_file, r.loop.slowest_pole_real_rad_s, r.loop.max_sensitivity,
              r.loop.s_at_2f, r.loop.s_at_3f, load_g, r.robustness.resonance_scale_min,
              r.robustness.resonance_scale_max);
  expect_relative(r.loop.slowest_pole_real_rad_s, expected.slowest_mode_rad_s, "slowest mode");
  expect_relative(r.loop.max_sensitivity, expected.max_sensitivity, "||S||inf");
  expect_relative(r.loop.s_at_2f, expected.s_at_2f, "|S(2f)|");
  expect_relative(r.loop.s_at_3f, expected.s_at_3f, "|S(3f)|");
  // Grid points (5 g and 0.01 steps): equal up to the rounding of the grid's arithmetic.
  EXPECT_NEAR(load_g, expected.max_stable_load_g, 1e-9) << "stable loads";
  EXPECT_NEAR(r.robustness.resonance_scale_min, expected.resonance_scale_min, 1e-9);
  EXPECT_NEAR(r.robustness.resonance_scale_max, expected.resonance_scale_max, 1e-9);
}

#define EXPECT_PINNED(figures) expect_pinned(pinned::figures, #figures)

TEST(Pinned, Paper50HzDesignTable) {
  EXPECT_PINNED(kPaper50Hz);
}
TEST(Pinned, Paper5HzDesignTable) {
  EXPECT_PINNED(kPaper5Hz);
}
TEST(Pinned, Paper50HzRobustDesignTable) {
  EXPECT_PINNED(kPaper50HzRobust);
}
TEST(Pinned, Paper5HzRobustDesignTable) {
  EXPECT_PINNED(kPaper5HzRobust);
}

}  // namespace
}  // namespace nanoservo::design::model
