#pragma once
// The report's Fig. 14 / Fig. 19 sections: per perturbed case the simulated indices of
// each antiwindup mode next to the linear robustness certificate of the shipped controller
// (report_linear_loop.hpp), the largest case each mode still holds, and the conclusion on the
// paper's claim "robust AW within the bounds up to 200 g, W-P oscillates above 150 g".
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "report_linear_loop.hpp"
#include "report_runs.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::report {

struct SweepCase {
  CaseSpec spec;
  LinearLoopCheck linear_f32;
  LinearLoopCheck linear_q31;
};

// One antiwindup mode over the cases in file order, from the f32 runs. Indices into
// SweepSummary::cases, −1 for none.
struct ModeReach {
  std::string aw;
  int last_held = -1;       // end of the unbroken chain from the first case that holds the bounds
  int last_bounded = -1;    // end of the unbroken chain that neither diverges nor faults
  int first_failed = -1;    // first case that diverges or faults
  int cases_held = 0;       // how many cases hold the bounds at all
  std::vector<bool> held;   // per case
  double l2_min_nm = -1.0;  // L2 over the cases without divergence or fault (−1: none)
  double l2_max_nm = -1.0;
};

struct SweepSummary {
  std::string scenario;
  std::string controller;  // the scenario's controller name (or the --controller directory)
  std::vector<SweepCase> cases;
  std::vector<ModeReach> modes;
  LinearStabilityRange range;  // of the f32 realization
  // Runs (case × mode × format) on a case whose linear loop in that format is unstable, and
  // how many of them diverge or fault in the simulation; and the linearly stable runs that fail.
  int linearly_unstable_runs = 0;
  int linearly_unstable_runs_failed = 0;
  int linearly_stable_runs = 0;
  int linearly_stable_runs_failed = 0;
};

// Whether a run holds the scenario's [targets] bounds (e_m, L2, sat[u]_m) without diverging.
[[nodiscard]] bool holds_bounds(const Scenario& s, const Metrics& m);
[[nodiscard]] bool failed(const Metrics& m);  // diverged or faulted

[[nodiscard]] SweepSummary summarize_sweep(const Scenario& s, const ControllerSet& controller,
                                           const std::string& controller_name,
                                           const RunTable& runs);

// "## heading", the table and the "largest case held" lines.
[[nodiscard]] std::string sweep_markdown(const Scenario& s, const SweepSummary& summary,
                                         const RunTable& runs, const std::string& heading);

// The conclusion on the paper's Fig. 19 claim from the two load sweeps (paper-weight design
// and robust design) and the two parameter sweeps.
[[nodiscard]] std::string paper_claim_markdown(const SweepSummary& paper_load,
                                               const SweepSummary& robust_load,
                                               const SweepSummary& paper_parameters,
                                               const SweepSummary& robust_parameters);

}  // namespace nanoservo::sim::report
