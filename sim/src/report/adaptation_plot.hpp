#pragma once
// The adaptive mode's model gain ĝ against time (tools/design/README.md, "Adaptive
// internal-model control"): one plot per adaptive run, beside tracking.png and control.png.
#include <filesystem>
#include <string>
#include <vector>

#include "run.hpp"

namespace nanoservo::sim {

// Writes PREFIXadaptation.png from the run's trace and returns its file name.
std::string write_adaptation_plot(const RunResult& result, const std::filesystem::path& dir,
                                  const std::string& prefix);

// `files` with the adaptation plot written and appended when the run recorded ĝ at every
// trace row (the adaptive mode), unchanged otherwise.
std::vector<std::string> with_adaptation_plot(const RunResult& result,
                                              const std::filesystem::path& dir,
                                              const std::string& prefix,
                                              std::vector<std::string> files);

}  // namespace nanoservo::sim
