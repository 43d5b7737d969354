// What sets raster-10hz's scan e_m (sim/README.md, "Triangle and raster references"): the
// triangle's odd harmonics that the internal model does not hold and the loop only attenuates by
// |S(kf)|, not the hysteresis. The window holds ten whole periods, so the DFT of e at kf over it
// separates the harmonics exactly (Parseval).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "run.hpp"
#include "scenario_runs.hpp"

namespace nanoservo::sim {
namespace {

// |E_k|: the amplitude of e at k·f over the window's samples.
double harmonic_nm(const std::vector<TraceRow>& trace, double t0, double t1, double hz) {
  std::complex<double> sum = 0.0;
  int n = 0;
  for (const TraceRow& row : trace) {
    if (row.t < t0 || row.t >= t1) continue;
    sum += row.e * std::polar(1.0, -2.0 * std::numbers::pi * hz * row.t);
    ++n;
  }
  return 2.0 * std::abs(sum) / n * 1e3;
}

TEST(RasterFloor, TenHertzScanErrorIsTheOddHarmonicsTheLoopDoesNotHold) {
  const Scenario s = load_scenario("raster-10hz");
  const std::optional<testing::Outcome> o = testing::run_both(s, "robust", "", "", true);
  if (!o) NANOSERVO_SKIP_OR_FAIL() << "no generated raster_10hz in this build";
  const std::vector<TraceRow>& trace = o->f32_trace;
  const double t0 = s.t0_s, t1 = s.t0_s + s.tf_s, f = s.reference.frequency_hz;
  double mean_square_nm2 = 0.0;
  int n = 0;
  for (const TraceRow& row : trace) {
    if (row.t < t0 || row.t >= t1) continue;
    mean_square_nm2 += row.e * row.e * 1e6;
    ++n;
  }
  mean_square_nm2 /= n;
  double odd_nm2 = 0.0;
  for (int k = 3; k < 60; k += 2) {
    const double e = harmonic_nm(trace, t0, t1, k * f);
    odd_nm2 += 0.5 * e * e;
  }
  // The internal model holds f (below 0.1 nm of 34.6 um); 3f ... 59f carry the error's power:
  // 99.8 % measured.
  EXPECT_LT(harmonic_nm(trace, t0, t1, f), 0.1);
  EXPECT_GT(odd_nm2 / mean_square_nm2, 0.99);
  // The hysteresis adds little: the linear stage's scan e_m is within 5 % (129.6 nm against
  // 132.6 nm).
  RUN_OR_SKIP(linear, s, "robust", "linear");
  EXPECT_NEAR(linear.f32.scan_e_m_nm, o->f32.scan_e_m_nm, 0.05 * o->f32.scan_e_m_nm);
}

// With the internal model at f and 3f (the most the loop holds: tools/designs/
// raster-10hz-harmonic.toml) both are gone, and what is left is 5f ... 13f: their amplitudes add
// up to 95.7 % of the scan e_m (36.0, 32.0, 19.9, 9.8 and 3.8 nm against 106.1 nm), so holding
// 5f and 7f as well is what 40 nm would take.
TEST(RasterFloor, TenHertzHarmonicModelLeavesFiveToThirteenF) {
  const Scenario s = load_scenario("raster-10hz-harmonic");
  const std::optional<testing::Outcome> o = testing::run_both(s, "robust", "", "", true);
  if (!o) NANOSERVO_SKIP_OR_FAIL() << "no generated raster_10hz_harmonic in this build";
  const double t0 = s.t0_s, t1 = s.t0_s + s.tf_s, f = s.reference.frequency_hz;
  EXPECT_LT(harmonic_nm(o->f32_trace, t0, t1, f), 0.1);
  EXPECT_LT(harmonic_nm(o->f32_trace, t0, t1, 3.0 * f), 0.1);
  double left_nm = 0.0;
  for (int k = 5; k <= 13; k += 2) left_nm += harmonic_nm(o->f32_trace, t0, t1, k * f);
  EXPECT_GT(left_nm, 0.9 * o->f32.scan_e_m_nm);
  EXPECT_GT(o->f32.scan_e_m_nm, 40.0);
}

}  // namespace
}  // namespace nanoservo::sim
