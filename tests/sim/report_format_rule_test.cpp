// The "Q31 within 10 % (or 1 nm) of float32" rule as report.md applies it, and the
// metrics.json keys its evidence rests on (where e_m was reached, the window samples clipped at
// σ1 and σ2): against the trace of the same run, sample by sample.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "controller_source.hpp"
#include "generated_controller.hpp"
#include "report_format_rule.hpp"
#include "report_runs.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

using report::apply_format_rule;

// 0.10 × 40 nm rounds to exactly 4 nm, so the edge can be probed to one ulp on each side.
TEST(FormatRule, TenPercentEdgeIsInclusiveToTheUlp) {
  EXPECT_TRUE(apply_format_rule(40.0, 44.0).met);
  EXPECT_FALSE(apply_format_rule(40.0, std::nextafter(44.0, 45.0)).met);
  EXPECT_DOUBLE_EQ(apply_format_rule(40.0, 44.0).allowed_nm, 4.0);
  EXPECT_DOUBLE_EQ(apply_format_rule(40.0, 44.0).relative, 0.10);
}

TEST(FormatRule, NegativeDifferencesCountByTheirMagnitude) {
  EXPECT_TRUE(apply_format_rule(40.0, 36.0).met);
  EXPECT_FALSE(apply_format_rule(40.0, std::nextafter(36.0, 35.0)).met);
  // The table1-5hz figures of sim/README.md: 17.8 against 26.0 nm is 31.5 % below.
  const report::FormatRuleCheck c = apply_format_rule(26.0, 17.8);
  EXPECT_FALSE(c.met);
  EXPECT_NEAR(c.relative, -8.2 / 26.0, 1e-15);
  EXPECT_NEAR(c.difference_nm, -8.2, 1e-14);
  // A negative f32 figure (not an index, but the rule is on |f32|) keeps the bound positive.
  EXPECT_TRUE(apply_format_rule(-40.0, -44.0).met);
}

TEST(FormatRule, OneNanometreFloorBelowTenNanometres) {
  // 0.092 nm against 1.05 nm: +1041 %, but within 1 nm.
  EXPECT_TRUE(apply_format_rule(0.092, 1.05).met);
  EXPECT_FALSE(apply_format_rule(0.5, 1.6).met);
  // At 2 nm the floor (1 nm), not 10 % (0.2 nm), is the bound, inclusive.
  EXPECT_DOUBLE_EQ(apply_format_rule(2.0, 3.0).allowed_nm, 1.0);
  EXPECT_TRUE(apply_format_rule(2.0, 3.0).met);
  EXPECT_FALSE(apply_format_rule(2.0, std::nextafter(3.0, 4.0)).met);
  // Below: 3 − (2 − 2⁻⁵²) = 1 + 2⁻⁵² is exact (2 − nextafter(1, 0) would round to 1).
  EXPECT_TRUE(apply_format_rule(3.0, 2.0).met);
  EXPECT_FALSE(apply_format_rule(3.0, std::nextafter(2.0, 1.0)).met);
  // Both zero: the relative difference is undefined, the 1 nm floor decides.
  EXPECT_TRUE(apply_format_rule(0.0, 0.0).met);
  EXPECT_TRUE(apply_format_rule(0.0, 1.0).met);
  EXPECT_FALSE(apply_format_rule(0.0, 1.5).met);
}

TEST(FormatRule, NonFiniteValuesNeverMeetIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(apply_format_rule(26.0, nan).met);
  EXPECT_FALSE(apply_format_rule(nan, 26.0).met);
  EXPECT_FALSE(apply_format_rule(26.0, inf).met);
  EXPECT_FALSE(apply_format_rule(inf, inf).met);
}

TEST(FormatRule, DivergedOrFaultedRunsAreNotComparable) {
  Metrics ok;
  Metrics diverged;
  diverged.diverged = true;
  diverged.divergence = "|e| = 21.000000 um > 20 um at t = 0.300000 s";
  Metrics faulted;
  faulted.fault = "q31 saturation at t = 0.271650 s";
  Metrics nonfinite;
  nonfinite.nonfinite = true;
  EXPECT_EQ(report::not_comparable_reason(ok, ok), "");
  EXPECT_EQ(report::not_comparable_reason(ok, diverged),
            "q31 diverged: |e| = 21.000000 um > 20 um at t = 0.300000 s");
  EXPECT_EQ(report::not_comparable_reason(faulted, ok),
            "f32 supervisor fault: q31 saturation at t = 0.271650 s");
  EXPECT_EQ(report::not_comparable_reason(nonfinite, ok), "f32 non-finite controller state");
  EXPECT_EQ(report::not_comparable_reason(diverged, faulted),
            "f32 diverged: |e| = 21.000000 um > 20 um at t = 0.300000 s; q31 supervisor fault: "
            "q31 saturation at t = 0.271650 s");
  // The fault that caused the divergence is not hidden behind it.
  Metrics both = diverged;
  both.fault = faulted.fault;
  EXPECT_EQ(report::not_comparable_reason(ok, both),
            "q31 supervisor fault: q31 saturation at t = 0.271650 s, then diverged: |e| = "
            "21.000000 um > 20 um at t = 0.300000 s");
}

report::Entry entry_with(double e_m_nm, double l2_nm) {
  report::Entry e;
  e.result.metrics.e_m_nm = e_m_nm;
  e.result.metrics.l2_nm = l2_nm;
  e.result.metrics.window_samples = 20000;
  e.result.stage.sigma1_v = 0.0;
  e.result.stage.sigma2_v = 10.0;
  e.result.reference_min_um = 0.0;
  e.result.reference_max_um = 100.0;
  return e;
}

// Three pairs (one met, one missing e_m with its evidence, one not comparable) and an f32 run
// without a Q31 partner, which is no pair.
TEST(FormatRule, SectionCountsPairsAndGivesTheEvidenceOfEachMiss) {
  report::RunTable runs;
  runs[{"a", "nominal", "robust", "f32", "paper"}] = entry_with(100.0, 50.0);
  runs[{"a", "nominal", "robust", "q31", "paper"}] = entry_with(105.0, 48.0);
  report::Entry f = entry_with(26.0, 2.18);
  f.result.metrics.e_m_signed_nm = -26.0;
  f.result.metrics.e_m_t_s = 1.10995;
  f.result.metrics.e_m_r_um = 0.0004;
  f.result.metrics.clipped_low_samples = 31;
  report::Entry q = entry_with(17.8, 1.98);
  q.result.metrics.e_m_signed_nm = -17.8;
  q.result.metrics.e_m_t_s = 1.7103;
  q.result.metrics.e_m_r_um = 0.003;
  q.result.metrics.clipped_low_samples = 29;
  q.result.metrics.clipped_high_samples = 2;
  runs[{"b", "nominal", "robust", "f32", "paper"}] = f;
  runs[{"b", "nominal", "robust", "q31", "paper"}] = q;
  runs[{"c", "nominal", "none", "f32", "paper"}] = entry_with(4000.0, 1200.0);
  report::Entry faulted = entry_with(20000.0, 9000.0);
  faulted.result.metrics.diverged = true;
  faulted.result.metrics.divergence = "|e| = 93.1 um > 20 um at t = 1.0 s";
  runs[{"c", "nominal", "none", "q31", "paper"}] = faulted;
  runs[{"d", "nominal", "robust", "f32", "paper"}] = entry_with(1.0, 1.0);

  const std::vector<report::FormatPair> pairs = report::format_pairs(runs);
  ASSERT_EQ(pairs.size(), 3U);
  EXPECT_TRUE(pairs[0].met());
  EXPECT_FALSE(pairs[1].met());
  EXPECT_FALSE(pairs[1].e_m.met);
  EXPECT_TRUE(pairs[1].l2.met);
  EXPECT_FALSE(pairs[2].met());
  EXPECT_EQ(pairs[2].not_comparable, "q31 diverged: |e| = 93.1 um > 20 um at t = 1.0 s");

  const std::string md = report::format_rule_markdown(runs);
  EXPECT_NE(md.find("**Summary:** 3 pairs; meeting the rule on e_m and L2: 1; missing it: 1; "
                    "not comparable: 1"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("Missed indices (1): b, robust, paper stage e_m (−31.5 %)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("f32 e = −26.00 nm at t = 1.10995 s, r = 0.000 µm (0.000 µm above the "
                    "reference minimum); q31 e = −17.80 nm at t = 1.71030 s, r = 0.003 µm (0.003 "
                    "µm above the reference minimum)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("In 1 of the 1 misses both formats' largest |e| lies within 0.5 µm of the "
                    "reference minimum"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("σ1 = 0.00 V / σ2 = 10.00 V: f32 31 / 0, q31 29 / 2 (of 20000)"),
            std::string::npos)
      << md;
  // The divergence's "|e|" is escaped: a bare '|' would split the table cell.
  EXPECT_NE(md.find("| c | nominal | none | paper | not comparable: q31 diverged: \\|e\\| = 93.1 "
                    "um > 20 um at t = 1.0 s | – | – | – | – | – | – | – |\n"),
            std::string::npos)
      << md;
  EXPECT_EQ(md.find("| d |"), std::string::npos) << md;
  // sim/README.md's measurement of table1-5hz is cited only when a table1-5hz index missed.
  EXPECT_EQ(md.find("For table1-5hz"), std::string::npos) << md;
  runs[{"table1-5hz", "nominal", "robust", "f32", "paper"}] = f;
  runs[{"table1-5hz", "nominal", "robust", "q31", "paper"}] = q;
  EXPECT_NE(report::format_rule_markdown(runs).find("For table1-5hz, sim/README.md"),
            std::string::npos);
}

TEST(FormatRule, PairsFollowTheCasesNaturalOrder) {
  report::RunTable runs;
  for (const char* label : {"100g", "25g", "nominal", "0g", "r0.90", "r0.95-damping-x2"}) {
    for (const char* numeric : {"f32", "q31"}) {
      runs[{"s", label, "robust", numeric, "paper"}] = entry_with(1000.0, 300.0);
    }
  }
  std::string order;
  for (const report::FormatPair& p : report::format_pairs(runs)) order += p.f32_key.label + " ";
  EXPECT_EQ(order, "nominal 0g 25g 100g r0.90 r0.95-damping-x2 ");
}

// What the trace itself gives over the window, computed as the definitions say (e_m = max |e|,
// its first sample; u < σ1, u > σ2), not as the loop does.
struct FromTrace {
  std::int64_t window = 0;
  std::int64_t low = 0;
  std::int64_t high = 0;
  double e_m_nm = 0.0;
  const TraceRow* at_e_m = nullptr;
};

FromTrace from_trace(const Scenario& s, const RunResult& r) {
  const auto first = static_cast<std::size_t>(std::llround(s.t0_s * s.sample_rate_hz));
  const auto last = static_cast<std::size_t>(std::llround((s.t0_s + s.tf_s) * s.sample_rate_hz));
  FromTrace w;
  for (std::size_t i = first; i <= last && i < r.trace.size(); ++i) {
    const TraceRow& row = r.trace[i];
    ++w.window;
    if (row.u < s.actuator.sigma1_v) ++w.low;
    if (row.u > s.actuator.sigma2_v) ++w.high;
    const double abs_e_nm = std::abs(row.e) * 1e3;
    if (w.at_e_m == nullptr || abs_e_nm > w.e_m_nm) {
      w.e_m_nm = abs_e_nm;
      w.at_e_m = &row;
    }
  }
  return w;
}

void expect_metrics_match_trace(const std::string& scenario_name, const std::string& numeric,
                                bool expect_low, bool expect_high) {
  const Scenario s = load_scenario(scenario_name);
  CONTROLLER_OR_SKIP(controller, s.controller);
  RunRequest request;
  request.aw = "robust";
  request.numeric = numeric;
  request.keep_trace = true;
  const RunResult r = run_case(s, scenario_cases(s).front(), request, controller);
  const std::string what = scenario_name + " " + numeric;
  ASSERT_FALSE(r.metrics.diverged) << what;
  ASSERT_EQ(r.trace.size(), static_cast<std::size_t>(r.metrics.samples)) << what;
  const FromTrace w = from_trace(s, r);
  ASSERT_NE(w.at_e_m, nullptr) << what;

  // The same samples: equal to the bit.
  EXPECT_EQ(r.metrics.window_samples, w.window) << what;
  EXPECT_EQ(r.metrics.e_m_nm, w.e_m_nm) << what;
  EXPECT_EQ(r.metrics.e_m_t_s, w.at_e_m->t) << what;
  EXPECT_EQ(r.metrics.e_m_r_um, w.at_e_m->r) << what;
  EXPECT_EQ(r.metrics.e_m_signed_nm, w.at_e_m->e * 1e3) << what;
  EXPECT_EQ(r.metrics.clipped_low_samples, w.low) << what;
  EXPECT_EQ(r.metrics.clipped_high_samples, w.high) << what;
  EXPECT_EQ(r.metrics.saturated_fraction,
            static_cast<double>(w.low + w.high) / static_cast<double>(w.window))
      << what;
  // Not vacuous: the bound this scenario reaches was reached, the other one not.
  EXPECT_EQ(w.low > 0, expect_low) << what << ": " << w.low << " samples below sigma1";
  EXPECT_EQ(w.high > 0, expect_high) << what << ": " << w.high << " samples above sigma2";

  // The loop without the trace (how `sim --all` runs most cases) gives the same keys.
  request.keep_trace = false;
  const RunResult untraced = run_case(s, scenario_cases(s).front(), request, controller);
  EXPECT_TRUE(untraced.trace.empty());
  EXPECT_EQ(untraced.metrics.e_m_nm, r.metrics.e_m_nm) << what;
  EXPECT_EQ(untraced.metrics.e_m_t_s, r.metrics.e_m_t_s) << what;
  EXPECT_EQ(untraced.metrics.e_m_r_um, r.metrics.e_m_r_um) << what;
  EXPECT_EQ(untraced.metrics.clipped_low_samples, r.metrics.clipped_low_samples) << what;
  EXPECT_EQ(untraced.metrics.clipped_high_samples, r.metrics.clipped_high_samples) << what;
}

// table1-5hz clips at σ1 = 0 V at the reference minima (sim/README.md, Fig. 12 and
// "table1-5hz: Q31 e_m against f32"), never at σ2 = 10 V.
TEST(FormatRuleEvidence, TableOneAt5HzKeysEqualTheTraceF32) {
  expect_metrics_match_trace("table1-5hz", "f32", true, false);
}
TEST(FormatRuleEvidence, TableOneAt5HzKeysEqualTheTraceQ31) {
  expect_metrics_match_trace("table1-5hz", "q31", true, false);
}
// table2-saturation clips at σ2 = 6.75 V at every crest, never at σ1.
TEST(FormatRuleEvidence, TableTwoKeysEqualTheTraceF32) {
  expect_metrics_match_trace("table2-saturation", "f32", false, true);
}

}  // namespace
}  // namespace nanoservo::sim
