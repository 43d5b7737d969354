#pragma once
// The robust step per number of internal-model pairs (tools/design/README.md, "Multi-mode
// internal model" and "MCU cost"): the single-model case "robust" and the multi-mode cases
// "robust-m3", "robust-m5" of the bench image, with the cost of each added pair and the share of
// the loop period at 170 MHz.
#include <nlohmann/json.hpp>
#include <ostream>
#include <vector>

#include "nanoservo/bench_target/image_run.hpp"

namespace nanoservo::bench_target {

// Rows for bench.json ("harmonic_steps"), and their table lines on `table`. A target and format
// without the multi-mode cases (float32 on the Cortex-M3) give no rows.
[[nodiscard]] nlohmann::json harmonic_steps(const std::vector<ImageResult>& images,
                                            double loop_rate_hz, double budget_clock_hz,
                                            std::ostream& table);

}  // namespace nanoservo::bench_target
