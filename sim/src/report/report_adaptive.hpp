#pragma once
// The adaptive internal-model mode in report.md (tools/design/README.md, "Adaptive
// internal-model control"): the paper's third column of Tables I and II beside the simulated
// runs, and whether the paper's ordering robust < W-P < adaptive IM reproduces, with the
// measured reason.
#include <string>

#include "report_runs.hpp"

namespace nanoservo::sim::report {

// Table I's adaptive [20] column (660.6 / 447.3 nm at 50 Hz, 211.9 / 140.8 nm at 5 Hz) beside
// the adaptive runs on the paper stage, with the model gain ĝ each run settled at.
std::string table1_adaptive_markdown(const RunTable& runs);

// The ordering paragraph of Table II for one scenario, on the paper and the stress stage.
std::string ordering_paragraph(const RunTable& runs, const std::string& scenario);

}  // namespace nanoservo::sim::report
