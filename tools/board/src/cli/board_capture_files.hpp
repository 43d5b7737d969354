#pragma once
// A capture's files, as `nanoservo sim` writes a run's (tools/board/README.md, "Capture
// files"): metrics.json, trace.csv and the figures, staged and moved into place whole.
#include <nlohmann/json.hpp>
#include <string>

#include "nanoservo/board/capture_outputs.hpp"
#include "scenario.hpp"

namespace nanoservo::cli {

// Throws UserError for a capture the indices cannot use (no record, r, y or u missing) or a
// figure gnuplot failed; nothing is written then. Returns "DIR/{metrics.json, ...}".
std::string write_capture_files(const sim::Scenario& scenario, const board::CaptureResult& capture,
                                const board::CaptureWindow& window,
                                const board::CaptureContext& context, const std::string& out,
                                bool plots, nlohmann::json* metrics_out);

}  // namespace nanoservo::cli
