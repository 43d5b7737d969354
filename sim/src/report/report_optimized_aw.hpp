#pragma once
// report.md's "Optimized antiwindup beside Prop. 1 and W-P": the θ̃1 of
// tools/designs/paper-50hz-optimized.toml (tools/design/README.md, "Optimized antiwindup") in
// table2-saturation-optimized, beside table2-saturation's Prop. 1 (robust) and W-P runs, at the
// scenario's conditions and at three it was not optimized for: the interference on, σ2 = 6.6 V
// and the stress stage. Each scheme in f32 and Q31.
#include <filesystem>
#include <string>
#include <vector>

#include "report.hpp"
#include "run.hpp"

namespace nanoservo::sim::report {

inline constexpr const char* kOptimizedScenario = "table2-saturation-optimized";
inline constexpr const char* kOptimizedController = "paper_50hz_optimized";

// One condition of the comparison.
struct AwCondition {
  std::string label;   // "σ2 = 6.75 V (table2-saturation)", ...
  std::string folder;  // below optimized-aw/
  bool interference = false;
  double sigma2_v = 0.0;  // 0: the scenario's
  std::string stage;      // empty: the scenario's
};
[[nodiscard]] std::vector<AwCondition> aw_conditions();

struct AwComparisonRun {
  std::string condition;  // AwCondition::folder
  std::string scheme;     // "optimized", "prop1", "wp"
  std::string numeric;
  Metrics metrics;
};

// The 3 schemes × 2 formats at every condition; each run's metrics.json under
// dir/optimized-aw/ when dir is not empty.
[[nodiscard]] std::vector<AwComparisonRun> run_aw_comparison(const std::filesystem::path& dir,
                                                             const AllOptions& options);

[[nodiscard]] std::string aw_comparison_markdown(const std::vector<AwComparisonRun>& runs);

// Runs the comparison and returns the section; empty with --controller (one controller for
// every scenario leaves nothing to compare) or when the optimized controller is not built.
[[nodiscard]] std::string aw_comparison_section(const std::filesystem::path& dir,
                                                const AllOptions& options);

}  // namespace nanoservo::sim::report
