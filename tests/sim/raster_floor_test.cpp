// What sets raster-10hz's scan e_m (sim/README.md, "Triangle and raster references"): the
// triangle's odd harmonics that the internal model does not hold and the loop only attenuates by
// |S(kf)|, not the hysteresis; and what the harmonic internal model leaves of it. The window holds
// ten whole periods, so the DFT of e at kf over it separates the harmonics exactly (Parseval).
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

// Mean square of e over the window, nm², and the power of its odd harmonics from k0·f up to
// 59f (each |E_k|²/2), nm².
double mean_square_nm2(const std::vector<TraceRow>& trace, double t0, double t1) {
  double sum = 0.0;
  int n = 0;
  for (const TraceRow& row : trace) {
    if (row.t < t0 || row.t >= t1) continue;
    sum += row.e * row.e * 1e6;
    ++n;
  }
  return sum / n;
}

double odd_harmonics_power_nm2(const std::vector<TraceRow>& trace, double t0, double t1, double hz,
                               int k0) {
  double power = 0.0;
  for (int k = k0; k < 60; k += 2) {
    const double e = harmonic_nm(trace, t0, t1, k * hz);
    power += 0.5 * e * e;
  }
  return power;
}

TEST(RasterFloor, TenHertzScanErrorIsTheOddHarmonicsTheLoopDoesNotHold) {
  const Scenario s = load_scenario("raster-10hz");
  const std::optional<testing::Outcome> o = testing::run_both(s, "robust", "", "", true);
  if (!o) NANOSERVO_SKIP_OR_FAIL() << "no generated raster_10hz in this build";
  const std::vector<TraceRow>& trace = o->f32_trace;
  const double t0 = s.t0_s, t1 = s.t0_s + s.tf_s, f = s.reference.frequency_hz;
  const double odd_nm2 = odd_harmonics_power_nm2(trace, t0, t1, f, 3);
  // The internal model holds f (below 0.1 nm of 34.6 um); 3f ... 59f carry the error's power:
  // 99.8 % measured.
  EXPECT_LT(harmonic_nm(trace, t0, t1, f), 0.1);
  EXPECT_GT(odd_nm2 / mean_square_nm2(trace, t0, t1), 0.99);
  // The hysteresis adds little: the linear stage's scan e_m is within 5 % (129.6 nm against
  // 132.6 nm).
  RUN_OR_SKIP(linear, s, "robust", "linear");
  EXPECT_NEAR(linear.f32.scan_e_m_nm, o->f32.scan_e_m_nm, 0.05 * o->f32.scan_e_m_nm);
}

// With the internal model at f and its odd harmonics to 9f (tools/designs/
// raster-10hz-harmonic.toml) those five are gone (below 0.1 nm each of up to 34.6 um) and the
// scan e_m meets its 40 nm bound (0.05 % of the range) in both formats. What is left is the
// harmonics from 11f on, the first the set does not hold: 11f ... 59f carry 83 % of e's power
// (8.1 nm at 11f, 4.0 nm at 13f).
TEST(RasterFloor, TenHertzHarmonicModelMeetsTheScanBoundAndLeavesElevenFOn) {
  const Scenario s = load_scenario("raster-10hz-harmonic");
  const std::optional<testing::Outcome> o = testing::run_both(s, "robust", "", "", true);
  if (!o) NANOSERVO_SKIP_OR_FAIL() << "no generated raster_10hz_harmonic in this build";
  const double t0 = s.t0_s, t1 = s.t0_s + s.tf_s, f = s.reference.frequency_hz;
  for (int k = 1; k <= 9; k += 2) {
    EXPECT_LT(harmonic_nm(o->f32_trace, t0, t1, k * f), 0.1) << k << "f";
  }
  const double left_nm2 = odd_harmonics_power_nm2(o->f32_trace, t0, t1, f, 11);
  EXPECT_GT(left_nm2 / mean_square_nm2(o->f32_trace, t0, t1), 0.75);
  EXPECT_LE(o->f32.scan_e_m_nm, 40.0);
  EXPECT_LE(o->q31.scan_e_m_nm, 40.0);
}

}  // namespace
}  // namespace nanoservo::sim
