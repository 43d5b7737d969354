#pragma once
// Table I with the multi-mode internal model (tools/design/README.md, "Multi-mode internal
// model"): the table1-*-harmonic runs beside the single-model table1-* runs and the paper's
// figures, with each harmonic scenario's target verdicts.
#include <string>

#include "report_runs.hpp"

namespace nanoservo::sim::report {

[[nodiscard]] std::string harmonic_markdown(const RunTable& runs);

}  // namespace nanoservo::sim::report
