// Fig. 17 without antiwindup, as a function of the saturation depth (sim/README.md, "Fig. 17").
// At the scenario's sigma2 = 6.75 V the loop without antiwindup settles into a bounded orbit
// (Fig17.WithoutAntiwindupF32SettlesIntoABoundedOrbit). The orbit grows as
// sigma2 drops (measured: 6.72 V 10.3 um, 6.70 V 13.7 um), and from about 6.69 V the first
// saturation at the end of the reference ramp winds the internal model up into a growing
// oscillation (error swings +3.0 um, then -10.9 um within 2 ms) until the stage moves faster
// than the supervisor's 48 mm/s encoder-jump limit (three times the reference's peak speed); the
// supervisor stops tracking and |e| passes 20 um. This test pins both sides of that statement at
// sigma2 = 6.60 V, 2 % deeper than the scenario: `none` must diverge, and robust AW must keep
// the same loop bounded. With the supervisor's jump and travel limits widened the oscillation
// does not keep growing: a flat 23.97-23.99 um orbit over 20 s at 6.60 V (beyond the 20 um
// limit), bounded down to 6.505 V (sim/README.md, "Fig. 17"; tests/sim/saturation_event_test.cpp
// for the same finding after a fast start-up or a large interference pulse).
#include <gtest/gtest.h>

#include <cstdio>

#include "controller_source.hpp"
#include "generated_controller.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

Metrics run_deeper(const ControllerSet& controller, const std::string& aw) {
  Scenario scenario = load_scenario("table2-saturation");
  scenario.actuator.sigma2_v = 6.60;
  RunRequest request;
  request.aw = aw;
  request.keep_trace = false;
  const RunResult r = run_case(scenario, scenario_cases(scenario).front(), request, controller);
  std::printf("sigma2 6.60 V, aw=%s f32: e_m %.1f nm, L2 %.1f nm%s%s%s\n", aw.c_str(),
              r.metrics.e_m_nm, r.metrics.l2_nm, r.metrics.diverged ? ", diverged: " : "",
              r.metrics.divergence.c_str(),
              r.metrics.fault.empty() ? "" : (", fault " + r.metrics.fault).c_str());
  return r.metrics;
}

TEST(SaturationDepth, WithoutAntiwindupTheLoopDivergesOnceTheSaturationDeepens) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  const Metrics none = run_deeper(paper, "none");
  EXPECT_TRUE(none.diverged);
  EXPECT_FALSE(none.fault.empty());  // the supervisor caught the oscillation
  const Metrics robust = run_deeper(paper, "robust");
  EXPECT_FALSE(robust.diverged) << robust.divergence;
  EXPECT_TRUE(robust.fault.empty()) << robust.fault;
  // Bounded: the 20 um divergence limit is what robust AW must stay well inside.
  EXPECT_LT(robust.e_m_nm, 10000.0);
}

}  // namespace
}  // namespace nanoservo::sim
