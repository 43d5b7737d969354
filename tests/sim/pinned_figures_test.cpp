// Pinned.*: the simulator's figures that README.md and sim/README.md quote, held to the values
// in tests/testing/include/nanoservo/testing/pinned_figures.hpp (which says how to update them).
// The acceptance bounds of the same runs are in tracking_targets_test.cpp; a 10 % regression passes
// those and fails these. Each test prints its measured figures as a line to copy into the header.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "nanoservo/testing/pinned_figures.hpp"
#include "report_optimized_aw.hpp"
#include "run.hpp"
#include "scenario_runs.hpp"

namespace nanoservo::sim {
namespace {

using testing::Outcome;

void expect_figure(double measured, double expected, const std::string& what) {
  if (expected == 0.0) {
    EXPECT_EQ(measured, 0.0) << what;
  } else {
    EXPECT_NEAR(measured, expected, pinned::kRelative * std::abs(expected)) << what;
  }
}

void expect_indices(const Metrics& m, const pinned::Indices& expected, const std::string& what) {
  EXPECT_FALSE(m.diverged) << what << ": " << m.divergence;
  EXPECT_TRUE(m.fault.empty()) << what << ": " << m.fault;
  expect_figure(m.e_m_nm, expected.e_m_nm, what + " e_m_nm");
  expect_figure(m.l2_nm, expected.l2_nm, what + " l2_nm");
  expect_figure(m.sat_u_m_v, expected.sat_u_m_v, what + " sat_u_m_v");
}

std::string braced(const Metrics& m) {
  char text[96];
  std::snprintf(text, sizeof text, "{%.6g, %.6g, %.6g}", m.e_m_nm, m.l2_nm, m.sat_u_m_v);
  return text;
}

void expect_pinned(const Outcome& o, const pinned::BothFormats& expected, const char* name) {
  std::printf("pinned %s = {%s, %s};\n", name, braced(o.f32).c_str(), braced(o.q31).c_str());
  expect_indices(o.f32, expected.f32, std::string(name) + " f32");
  expect_indices(o.q31, expected.q31, std::string(name) + " q31");
}

#define EXPECT_PINNED(outcome, figure) expect_pinned(outcome, pinned::figure, #figure)

// A triangle's scan indices in the Indices slots of e_m and L2.
Metrics scan_indices(Metrics m) {
  EXPECT_TRUE(m.scan);
  m.e_m_nm = m.scan_e_m_nm;
  m.l2_nm = m.scan_l2_nm;
  return m;
}

void expect_pinned_scan(const Outcome& o, const pinned::BothFormats& expected, const char* name) {
  Outcome scan = o;
  scan.f32 = scan_indices(o.f32);
  scan.q31 = scan_indices(o.q31);
  expect_pinned(scan, expected, name);
}

TEST(Pinned, Fig12At50Hz) {
  RUN_OR_SKIP(o, "fig12-50hz", "robust");
  EXPECT_PINNED(o, kFig12At50Hz);
}

TEST(Pinned, Fig12At5Hz) {
  RUN_OR_SKIP(o, "fig12-5hz", "robust");
  EXPECT_PINNED(o, kFig12At5Hz);
}

TEST(Pinned, TableOneAt50Hz) {
  RUN_OR_SKIP(o, "table1-50hz", "robust");
  EXPECT_PINNED(o, kTableOneAt50Hz);
}

TEST(Pinned, TableOneAt5Hz) {
  RUN_OR_SKIP(o, "table1-5hz", "robust");
  EXPECT_PINNED(o, kTableOneAt5Hz);
}

TEST(Pinned, TableTwoRobust) {
  RUN_OR_SKIP(o, "table2-saturation", "robust");
  EXPECT_PINNED(o, kTableTwoRobust);
}

TEST(Pinned, RasterScanAt10Hz) {
  RUN_OR_SKIP(o, "raster-10hz", "robust");
  expect_pinned_scan(o, pinned::kRaster10HzScan, "kRaster10HzScan");
}

TEST(Pinned, RasterScanAt25Hz) {
  RUN_OR_SKIP(o, "raster-25hz", "robust");
  expect_pinned_scan(o, pinned::kRaster25HzScan, "kRaster25HzScan");
}

TEST(Pinned, RasterScanAt50Hz) {
  RUN_OR_SKIP(o, "raster-50hz", "robust");
  expect_pinned_scan(o, pinned::kRaster50HzScan, "kRaster50HzScan");
}

TEST(Pinned, RasterScanAt10HzHarmonic) {
  RUN_OR_SKIP(o, "raster-10hz-harmonic", "robust");
  expect_pinned_scan(o, pinned::kRaster10HzHarmonicScan, "kRaster10HzHarmonicScan");
}

TEST(Pinned, RasterScanAt25HzHarmonic) {
  RUN_OR_SKIP(o, "raster-25hz-harmonic", "robust");
  expect_pinned_scan(o, pinned::kRaster25HzHarmonicScan, "kRaster25HzHarmonicScan");
}

TEST(Pinned, RasterScanAt50HzHarmonic) {
  RUN_OR_SKIP(o, "raster-50hz-harmonic", "robust");
  expect_pinned_scan(o, pinned::kRaster50HzHarmonicScan, "kRaster50HzHarmonicScan");
}

TEST(Pinned, TableTwoWestonPostlethwaite) {
  RUN_OR_SKIP(o, "table2-saturation", "wp");
  EXPECT_PINNED(o, kTableTwoWestonPostlethwaite);
}

// ĝ is held to 1e-4, not kRelative: 1 % of ĝ is larger than 1 - ĝ itself (0.6 %), the
// hysteresis' whole effect on the equivalent gain.
void expect_model_gain(const Outcome& o, const pinned::ModelGains& expected, const char* name) {
  std::printf("pinned %s = {%.6f, %.6f};\n", name, o.f32.model_gain_end, o.q31.model_gain_end);
  EXPECT_NEAR(o.f32.model_gain_end, expected.f32, 1e-4) << name << " f32";
  EXPECT_NEAR(o.q31.model_gain_end, expected.q31, 1e-4) << name << " q31";
}

TEST(Pinned, TableOneAt50HzAdaptive) {
  RUN_OR_SKIP(o, "table1-50hz", "adaptive");
  EXPECT_PINNED(o, kTableOneAt50HzAdaptive);
  expect_model_gain(o, pinned::kModelGainTableOneAt50Hz, "kModelGainTableOneAt50Hz");
}

TEST(Pinned, TableOneAt5HzAdaptive) {
  RUN_OR_SKIP(o, "table1-5hz", "adaptive");
  EXPECT_PINNED(o, kTableOneAt5HzAdaptive);
}

TEST(Pinned, TableTwoAdaptive) {
  RUN_OR_SKIP(o, "table2-saturation", "adaptive");
  EXPECT_PINNED(o, kTableTwoAdaptive);
  expect_model_gain(o, pinned::kModelGainTableTwo, "kModelGainTableTwo");
}

TEST(Pinned, TableTwoOptimized) {
  RUN_OR_SKIP(o, "table2-saturation-optimized", "robust");
  EXPECT_PINNED(o, kTableTwoOptimized);
}

// The report section's own runs (report_optimized_aw.hpp), each condition against its pins.
TEST(Pinned, OptimizedAntiwindupCarryOver) {
  try {
    (void)builtin_controller(report::kOptimizedController);
  } catch (const ScenarioError&) {
    GTEST_SKIP() << "no generated paper_50hz_optimized";
  }
  const std::vector<report::AwComparisonRun> runs = report::run_aw_comparison({}, {});
  const auto metrics = [&](const std::string& condition, const std::string& scheme,
                           const std::string& numeric) {
    for (const report::AwComparisonRun& r : runs) {
      if (r.condition == condition && r.scheme == scheme && r.numeric == numeric) return r.metrics;
    }
    ADD_FAILURE() << condition << " " << scheme << " " << numeric << " did not run";
    return Metrics{};
  };
  const auto check = [&](const std::string& condition, const pinned::AwComparison& expected,
                         const char* name) {
    const std::pair<const char*, const pinned::BothFormats*> schemes[] = {
        {"optimized", &expected.optimized}, {"prop1", &expected.prop1}, {"wp", &expected.wp}};
    std::ostringstream line;
    line << "pinned " << name << " = {";
    for (const auto& [scheme, figures] : schemes) {
      line << "{" << braced(metrics(condition, scheme, "f32")) << ", "
           << braced(metrics(condition, scheme, "q31")) << "}"
           << (figures == &expected.wp ? "};" : ", ");
    }
    std::printf("%s\n", line.str().c_str());
    for (const auto& [scheme, figures] : schemes) {
      expect_indices(metrics(condition, scheme, "f32"), figures->f32,
                     condition + " " + scheme + " f32");
      expect_indices(metrics(condition, scheme, "q31"), figures->q31,
                     condition + " " + scheme + " q31");
    }
  };
  check("interference", pinned::kAwInterference, "kAwInterference");
  check("sigma2-6.60", pinned::kAwSigma2At6p6, "kAwSigma2At6p6");
  check("stress", pinned::kAwStress, "kAwStress");
}

}  // namespace
}  // namespace nanoservo::sim
