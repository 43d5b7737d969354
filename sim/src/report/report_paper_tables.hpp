#pragma once
// The report's comparison with the paper's own figures: Fig. 12, Table I and Table II beside the
// simulated runs, each table with the targets' verdicts and, for Table II, whether the paper's
// ordering of the antiwindup modes reproduces.
#include <string>

#include "report_runs.hpp"

namespace nanoservo::sim::report {

// Fig. 12 (hysteresis off): the paper's bound, the linear-stage runs and the stress-stage runs.
std::string fig12_markdown(const RunTable& runs);

// Table I (robust AW without saturation) with its clipping counts, then the other modes.
std::string table1_markdown(const RunTable& runs);

// Table II (input saturation) on the paper and the stress stage, then the ordering paragraph.
std::string table2_markdown(const RunTable& runs);

}  // namespace nanoservo::sim::report
