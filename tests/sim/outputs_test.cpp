// What a user looks at in a run's folder: where control.png's zoom-in looks.
#include <gtest/gtest.h>

#include "controller_source.hpp"
#include "outputs.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

RunResult traced_run(const std::string& name) {
  const Scenario s = load_scenario(name);
  RunRequest request;  // robust, f32, the scenario's stage, with the trace
  return run_case(s, scenario_cases(s).front(), request, builtin_controller(s.controller));
}

// Table I at 5 Hz clips only at σ1 = 0 V, at the reference minima (report.md's Table I
// sentence); the zoom-in showed the peak of u against σ2 = 10 V, 3.1 V away, with no clipping
// in view. It must look at the minimum against σ1.
TEST(SaturationZoom, TableOneAt5HzLooksAtTheMinimumAgainstSigmaOne) {
  const RunResult r = traced_run("table1-5hz");
  ASSERT_GT(r.metrics.clipped_low_samples, 0);
  ASSERT_EQ(r.metrics.clipped_high_samples, 0);
  const SaturationZoom zoom = saturation_zoom(r);
  EXPECT_TRUE(zoom.at_lower);
  EXPECT_DOUBLE_EQ(zoom.bound_v, r.stage.sigma1_v);
  EXPECT_DOUBLE_EQ(zoom.u_v, r.metrics.u_min_v);
  EXPECT_GE(zoom.t_s, r.t0_s);
  EXPECT_LE(zoom.t_s, r.t0_s + r.tf_s);
}

// Table II saturates at σ2 = 6.75 V (u's peak passes it by sat[u]_m): the zoom-in stays there.
TEST(SaturationZoom, TableTwoLooksAtThePeakAgainstSigmaTwo) {
  const RunResult r = traced_run("table2-saturation");
  ASSERT_GT(r.metrics.clipped_high_samples, 0);
  const SaturationZoom zoom = saturation_zoom(r);
  EXPECT_FALSE(zoom.at_lower);
  EXPECT_DOUBLE_EQ(zoom.bound_v, 6.75);
  EXPECT_DOUBLE_EQ(zoom.u_v, r.metrics.u_max_v);
  EXPECT_NEAR(zoom.u_v - zoom.bound_v, r.metrics.sat_u_m_v, 1e-12);
}

// Fig. 12's ideal-sensor runs track to 0.02-0.1 nm; one decimal printed their L2[e] as "0.0 nm"
// in report.md and the summary. From 1 nm up the 0.1 nm step stays.
TEST(Nanometres, SubNanometreIndicesKeepThreeDecimals) {
  EXPECT_EQ(nanometres(0.0214), "0.021 nm");
  EXPECT_EQ(nanometres(0.0916), "0.092 nm");
  EXPECT_EQ(nanometres(0.0), "0.000 nm");
  EXPECT_EQ(nanometres(0.9994), "0.999 nm");
  EXPECT_EQ(nanometres(1.0), "1.0 nm");
  EXPECT_EQ(nanometres(289.66), "289.7 nm");
}

}  // namespace
}  // namespace nanoservo::sim
