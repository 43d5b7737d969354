// The report's Fig. 14 / Fig. 19 sections: the linear robustness certificate computed
// from the shipped controllers' realized coefficients must agree with the design tool's grid
// (design.json robustness figures), it must predict the simulation (case by case on the
// `linear` stage; on the hysteretic `paper` stage for the cases unstable at every frozen
// hysteresis slope), and the sections must carry it next to the simulated indices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "controller_source.hpp"
#include "generated_controller.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "report_linear_loop.hpp"
#include "report_sweeps.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {
namespace {

// `nanoservo design tools/designs/paper-50hz.toml` writes robustness.max_stable_load_g = 110 on
// its 5 g load grid (stable at 110 g, unstable at 115 g) and resonance_scale_range [0.90, 1.2]
// on its 0.01 grid (unstable at 0.89), for the designed (unquantized) K. The realized K differs
// from it by the realization's verified pole/zero tolerances only, so the limits on the finer
// grids here must fall into the same grid cells: load limit in [110, 115) g, lower scale limit
// in (0.89, 0.90].
TEST(LinearCertificate, PaperDesignLimitsAgreeWithTheDesignToolGrid) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  const Scenario s = load_scenario("fig19-load");
  for (const std::string numeric : {"f32", "q31"}) {
    SCOPED_TRACE(numeric);
    const LinearStabilityRange r = linear_stability_range(paper, linear_loop_setup(s, numeric));
    std::printf("paper_50hz %s: stable to %.0f g, scales %.3f-%.3f\n", numeric.c_str(),
                r.max_stable_load_g, r.stable_scale_min, r.stable_scale_max);
    EXPECT_GE(r.max_stable_load_g, 110.0);
    EXPECT_LT(r.max_stable_load_g, 115.0);
    EXPECT_GT(r.stable_scale_min, 0.89);
    EXPECT_LE(r.stable_scale_min, 0.90 + 1e-9);
    EXPECT_GE(r.stable_scale_max, 1.2);  // the design grid's upper end is stable
  }
}

TEST(LinearCertificate, PaperDesignIsUnstableAt150gAndRobustDesignStableAt200g) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  CONTROLLER_OR_SKIP(robust, "paper_50hz_robust");
  const Scenario s = load_scenario("fig19-load");
  for (const std::string numeric : {"f32", "q31"}) {
    SCOPED_TRACE(numeric);
    const LinearLoopSetup setup = linear_loop_setup(s, numeric);
    const LinearLoopCheck nominal =
        check_linear_loop(paper, nanoservo::stage::kIdentifiedPhysics, setup);
    const LinearLoopCheck loaded = check_linear_loop(
        paper, nanoservo::stage::with_load(nanoservo::stage::kIdentifiedPhysics, 0.150), setup);
    const LinearLoopCheck robust_loaded = check_linear_loop(
        robust, nanoservo::stage::with_load(nanoservo::stage::kIdentifiedPhysics, 0.200), setup);
    std::printf(
        "%s: paper 0 g %.2f rad/s |z| %.7f; paper 150 g %.2f rad/s |z| %.7f; robust 200 g "
        "%.2f rad/s |z| %.7f\n",
        numeric.c_str(), nominal.max_real_rad_s, nominal.max_pole_radius, loaded.max_real_rad_s,
        loaded.max_pole_radius, robust_loaded.max_real_rad_s, robust_loaded.max_pole_radius);
    EXPECT_TRUE(nominal.stable);
    EXPECT_LT(nominal.max_real_rad_s, 0.0);
    EXPECT_FALSE(loaded.stable);
    EXPECT_GT(loaded.max_real_rad_s, 0.0);
    EXPECT_TRUE(robust_loaded.stable);
    // Radius and continuous-equivalent real part are the same fact: ln|z|·fs.
    EXPECT_NEAR(std::log(loaded.max_pole_radius) * s.sample_rate_hz, loaded.max_real_rad_s,
                1e-9 * std::abs(loaded.max_real_rad_s) + 1e-9);
    const LinearStabilityRange r = linear_stability_range(robust, setup);
    EXPECT_GE(r.max_stable_load_g, 200.0);  // design.json: certified over 0-200 g
    EXPECT_LE(r.stable_scale_min, 0.8 + 1e-9);
    EXPECT_GE(r.stable_scale_max, 1.2 - 1e-9);
  }
}

// The Q31 coefficients realize the same loop: the slowest closed-loop mode of every sweep case
// agrees with the float32 realization's to 1 % (realize verifies poles to far tighter relative
// tolerances; 1 % still separates a stable from an unstable verdict away from the boundary).
TEST(LinearCertificate, Q31AndF32RealizationsGiveTheSameLoop) {
  for (const std::string name : {"fig19-load", "fig14-parameters", "fig19-load-robust-design",
                                 "fig14-parameters-robust-design"}) {
    const Scenario s = load_scenario(name);
    CONTROLLER_OR_SKIP(controller, s.controller);
    for (const CaseSpec& c : s.cases) {
      const LinearLoopCheck f =
          check_linear_loop(controller, case_physics(c), linear_loop_setup(s, "f32"));
      const LinearLoopCheck q =
          check_linear_loop(controller, case_physics(c), linear_loop_setup(s, "q31"));
      EXPECT_EQ(f.stable, q.stable) << name << " " << c.label;
      EXPECT_NEAR(q.max_real_rad_s, f.max_real_rad_s, 0.01 * std::abs(f.max_real_rad_s))
          << name << " " << c.label;
    }
  }
}

// No antiwindup scheme acts on a loop with ũ = 0. On the `linear` stage preset (no hysteresis,
// gain compensation 1) the simulated stage is the certificate's G, so the certificate and the
// simulation must agree case by case: every case the linear loop calls unstable fails (diverges
// or faults) in both antiwindup modes, and every case it calls stable holds (the saturation at
// sigma2 = 6.75 V is shallow enough for both modes, which the runs confirm). There must be such
// unstable cases: the loads of 125 g and more (r0.90 is still barely stable, -4.75 rad/s).
// Measured (f32): 125 g (+28.07 rad/s) faults at 0.199 s, 150 g (+81.87) at 0.079 s, 175 g at
// 0.057 s, 200 g at 0.045-0.051 s; every stable case holds (r0.90: robust 1294.4 nm,
// W-P 1734.5 nm).
TEST(LinearCertificate, PaperDesignOnTheLinearStageFailsExactlyWhereTheLinearLoopIsUnstable) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  int unstable_cases = 0;
  for (const std::string name : {"fig19-load", "fig14-parameters"}) {
    const Scenario s = load_scenario(name);
    const LinearLoopSetup setup = linear_loop_setup(s, "f32");
    for (const CaseSpec& c : s.cases) {
      const LinearLoopCheck linear = check_linear_loop(paper, case_physics(c), setup);
      if (c.load_g >= 125.0) {
        EXPECT_FALSE(linear.stable) << name << " " << c.label;
      }
      if (!linear.stable) ++unstable_cases;
      for (const std::string aw : {"robust", "wp"}) {
        RunRequest request;
        request.aw = aw;
        request.stage_preset = "linear";
        request.keep_trace = false;
        const Metrics m = run_case(s, c, request, paper).metrics;
        EXPECT_EQ(report::failed(m), !linear.stable)
            << name << " " << c.label << " " << aw << ": linear loop max Re "
            << linear.max_real_rad_s << " rad/s, run e_m " << m.e_m_nm << " nm, "
            << (m.diverged ? m.divergence : "not diverged") << ", fault '" << m.fault << "'";
      }
    }
  }
  EXPECT_GE(unstable_cases, 4);  // 125, 150, 175, 200 g at least
}

// The linear loop of the `paper` stage around its orbit. With h ahead of the electrical pole
// (31), v_p' = p_e (u - h - v_p), and the Bouc-Wen slope g = dh/dv_p frozen, a perturbation
// obeys dv_p' = p_e (du - (1 + g) dv_p): the electrical pole moves to p_e (1 + g) and the static
// gain to comp / (1 + g), comp the calibration's gain compensation (force constant scaled,
// plant_setup). Over the orbit g spans [0, A] (B = Gamma: g = A exactly on every branch after a
// reversal until h crosses zero: 36 % of the samples in the 125 g runs, mean g 0.126, counted
// from the runs' traces by a scratch program that is not in the tree). The slope
// changes at the 50 Hz orbit's pace, 8 times slower than the ~410 Hz mode that goes unstable,
// so frozen slopes describe that mode; this is a heuristic (the loop is time-varying and also
// clips ~10 % of each period), not a certificate of the nonlinear loop.
nanoservo::stage::StagePhysics frozen_slope_stage(nanoservo::stage::StagePhysics stage,
                                                  double gain_compensation, double slope) {
  stage.force_per_volt_n_per_v *= gain_compensation / (1.0 + slope);
  stage.electrical_pole_rad_s *= 1.0 + slope;
  return stage;
}

// On the `paper` stage the certificate's G is only one point of that band. A case whose frozen
// loop is unstable at every slope in [0, A] has no stable phase to ride on, so it must fail in
// both antiwindup modes; there must be such cases (150, 175, 200 g). Cases stable at some slope
// are not asserted either way. Measured (f32, paper_50hz, max Re at g = 0 / g = A, rad/s):
//   125 g: +10.22 / -0.84, stable only near g = A (+0.60 at 0.9 A). G itself gives +28.07.
//     Scaling only the force constant over [comp / (1 + A), comp] = [0.929, 1.128] gives
//     +33.42 / +10.22: the gain band alone does not explain it (more gain stabilizes here, from
//     1.185 G on); the faster electrical pole does. The simulation holds: robust 1192.1 nm /
//     442.6 nm / 0.069 V, W-P 1479.5 nm / 672.4 nm / 0.090 V (20 s, scratch program: 1.18-1.20
//     um and 1.47-1.48 um in every 0.5 s bin). The per-slope figures print with this test.
//   150 g: +66.60 / +50.81, 175 g: +116.64 / +96.82, 200 g: +161.28 / +138.06: all fail
//     (position outside travel at 0.057-0.101 s, 200 g encoder jump at 0.050-0.051 s).
//   100 g and below, r0.90 (-20.10 / -33.37) and the damping cases: stable at every slope.
TEST(LinearCertificate, PaperDesignOnThePaperStageFailsWhereTheLoopIsUnstableAtEverySlope) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  const BoucWenParameters hysteresis = hysteresis_preset("paper");
  const double comp =
      calibrate_hysteresis(hysteresis, nanoservo::stage::kIdentifiedPhysics).gain_compensation;
  constexpr int kSlopes = 10;  // [0, A] in tenths
  int unstable_over_band = 0;
  for (const std::string name : {"fig19-load", "fig14-parameters"}) {
    const Scenario s = load_scenario(name);
    ASSERT_EQ(s.stage.preset, "paper") << name;
    const LinearLoopSetup setup = linear_loop_setup(s, "f32");
    for (const CaseSpec& c : s.cases) {
      bool stable_at_some_slope = false;
      double least_real = HUGE_VAL;
      double at_zero = 0.0;
      double at_a = 0.0;
      for (int i = 0; i <= kSlopes; ++i) {
        const double slope = hysteresis.a * i / kSlopes;
        const LinearLoopCheck frozen =
            check_linear_loop(paper, frozen_slope_stage(case_physics(c), comp, slope), setup);
        stable_at_some_slope = stable_at_some_slope || frozen.stable;
        least_real = std::min(least_real, frozen.max_real_rad_s);
        if (i == 0) at_zero = frozen.max_real_rad_s;
        if (i == kSlopes) at_a = frozen.max_real_rad_s;
      }
      std::printf("%s %s: max Re %+.2f rad/s at g = 0, %+.2f at g = A, least %+.2f\n", name.c_str(),
                  c.label.c_str(), at_zero, at_a, least_real);
      if (stable_at_some_slope) continue;
      ++unstable_over_band;
      for (const std::string aw : {"robust", "wp"}) {
        RunRequest request;
        request.aw = aw;
        request.keep_trace = false;
        const Metrics m = run_case(s, c, request, paper).metrics;
        EXPECT_TRUE(report::failed(m))
            << name << " " << c.label << " " << aw << ": frozen-slope loop unstable at every "
            << "slope (least max Re " << least_real << " rad/s) but the run neither diverged nor "
            << "faulted, e_m " << m.e_m_nm << " nm";
      }
    }
  }
  EXPECT_GE(unstable_over_band, 3);  // 150, 175, 200 g at least
}

// The table row of `label` and antiwindup mode `aw`, or "".
std::string row_of(const std::string& markdown, const std::string& label, const std::string& aw) {
  std::size_t at = 0;
  while ((at = markdown.find("\n| " + label + " | ", at)) != std::string::npos) {
    const std::string row = markdown.substr(at + 1, markdown.find('\n', at + 1) - at - 1);
    if (row.find(" Hz | " + aw + " | ") != std::string::npos) return row;
    ++at;
  }
  return "";
}

// The sections exist and carry the certificate next to the simulated indices.
TEST(ReportSweeps, LoadSectionsShowTheLinearCertificateBesideTheRuns) {
  CONTROLLER_OR_SKIP(paper, "paper_50hz");
  CONTROLLER_OR_SKIP(robust, "paper_50hz_robust");
  const auto section = [](const std::string& name, const ControllerSet& controller,
                          const std::string& label, report::SweepSummary& summary) {
    const Scenario s = load_scenario(name);
    report::RunTable runs;
    for (const CaseSpec& c : s.cases) {
      if (c.label != label) continue;
      RunRequest request;
      request.aw = "robust";
      request.keep_trace = false;
      runs[{name, label, "robust", "f32", "paper"}].result = run_case(s, c, request, controller);
    }
    summary = report::summarize_sweep(s, controller, controller.origin, runs);
    return report::sweep_markdown(s, summary, runs, name + " section");
  };
  report::SweepSummary paper_summary, robust_summary;
  const std::string paper_md = section("fig19-load", paper, "150g", paper_summary);
  const std::string robust_md = section("fig19-load-robust-design", robust, "200g", robust_summary);
  EXPECT_NE(paper_md.find("## fig19-load section"), std::string::npos);
  EXPECT_NE(paper_md.find("controller " + paper.origin), std::string::npos);
  EXPECT_NE(robust_md.find("controller " + robust.origin), std::string::npos);
  const std::string paper_row = row_of(paper_md, "150g", "robust");
  const std::string robust_row = row_of(robust_md, "200g", "robust");
  std::printf("%s\n%s\n", paper_row.c_str(), robust_row.c_str());
  // Paper design, 150 g, robust AW: the run fails and the linear loop is unstable.
  EXPECT_NE(paper_row.find("**unstable** / **unstable**"), std::string::npos) << paper_row;
  EXPECT_TRUE(paper_row.find("| fault |") != std::string::npos ||
              paper_row.find("| diverged |") != std::string::npos)
      << paper_row;
  // Robust design, 200 g: stable in both formats, and the run holds the bounds.
  EXPECT_NE(robust_row.find("| stable / stable |"), std::string::npos) << robust_row;
  EXPECT_NE(robust_row.find("| yes |"), std::string::npos) << robust_row;
  EXPECT_EQ(paper_summary.linearly_unstable_runs, 1);
  EXPECT_EQ(paper_summary.linearly_unstable_runs_failed, 1);
  EXPECT_EQ(robust_summary.linearly_unstable_runs, 0);
  const std::string claim =
      report::paper_claim_markdown(paper_summary, robust_summary, paper_summary, robust_summary);
  EXPECT_NE(claim.find("## The paper's claim"), std::string::npos);
  EXPECT_NE(claim.find("**Verdict.**"), std::string::npos);
}

}  // namespace
}  // namespace nanoservo::sim
