// Table I with the multi-mode internal model {1, 3} (tools/design/README.md, "Multi-mode
// internal model"), float32 and Q31, against the single-model runs of the same scenarios.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "nanoservo/testing/pinned_figures.hpp"
#include "scenario_runs.hpp"

namespace nanoservo::sim {
namespace {

using testing::Outcome;

void expect_pinned(const Metrics& m, const pinned::Indices& pin, const char* numeric) {
  std::printf("%s: e_m %.6g nm, L2 %.6g nm, sat %.6g V\n", numeric, m.e_m_nm, m.l2_nm, m.sat_u_m_v);
  EXPECT_NEAR(m.e_m_nm, pin.e_m_nm, pinned::kRelative * pin.e_m_nm) << numeric;
  EXPECT_NEAR(m.l2_nm, pin.l2_nm, pinned::kRelative * pin.l2_nm) << numeric;
  EXPECT_NEAR(m.sat_u_m_v, pin.sat_u_m_v, pinned::kRelative * pin.sat_u_m_v) << numeric;
}

void expect_clean(const Metrics& m, const char* numeric) {
  EXPECT_FALSE(m.diverged) << numeric << ": " << m.divergence;
  EXPECT_TRUE(m.fault.empty()) << numeric << ": " << m.fault;
}

// The 5 Hz harmonics lie far below the bandwidth: the bounds of table1-5hz hold and no index
// is above the single model's in either format.
TEST(HarmonicTargets, TableOneAt5HzIsNoWorseThanTheSingleModel) {
  RUN_OR_SKIP(h, "table1-5hz-harmonic", "robust");
  RUN_OR_SKIP(s, "table1-5hz", "robust");
  for (const auto& [m, single, numeric] :
       {std::tuple{h.f32, s.f32, "f32"}, std::tuple{h.q31, s.q31, "q31"}}) {
    expect_clean(m, numeric);
    EXPECT_LE(m.e_m_nm, 60.0) << numeric;
    EXPECT_LE(m.l2_nm, 30.0) << numeric;
    EXPECT_LE(m.e_m_nm, single.e_m_nm) << numeric;
    EXPECT_LE(m.l2_nm, single.l2_nm) << numeric;
  }
  expect_pinned(h.f32, pinned::kTableOneAt5HzHarmonic.f32, "f32");
  expect_pinned(h.q31, pinned::kTableOneAt5HzHarmonic.q31, "q31");
}

// At 50 Hz the third harmonic goes and both indices fall below the single model's. The issue's
// 100 / 50 nm is a known shortfall (sim/README.md): what is left is the 5th to 9th harmonics at
// 250-450 Hz, where |S| is near or above 1; the pins hold the measured floor.
TEST(HarmonicTargets, TableOneAt50HzRemovesTheThirdHarmonicAndStopsAtTheFifthToNinth) {
  RUN_OR_SKIP(h, "table1-50hz-harmonic", "robust");
  RUN_OR_SKIP(s, "table1-50hz", "robust");
  for (const auto& [m, single, numeric] :
       {std::tuple{h.f32, s.f32, "f32"}, std::tuple{h.q31, s.q31, "q31"}}) {
    expect_clean(m, numeric);
    EXPECT_LT(m.e_m_nm, single.e_m_nm) << numeric;
    EXPECT_LT(m.l2_nm, single.l2_nm) << numeric;
    EXPECT_EQ(m.sat_u_m_v, 0.0) << numeric;
  }
  EXPECT_LE(std::abs(h.q31.e_m_nm - h.f32.e_m_nm), std::max(1.0, 0.1 * h.f32.e_m_nm));
  expect_pinned(h.f32, pinned::kTableOneAt50HzHarmonic.f32, "f32");
  expect_pinned(h.q31, pinned::kTableOneAt50HzHarmonic.q31, "q31");
}

}  // namespace
}  // namespace nanoservo::sim
