#include "nanoservo/bench_target/harmonic_steps.hpp"

#include <algorithm>
#include <iomanip>
#include <string>

namespace nanoservo::bench_target {
namespace {

const CaseResult* step_case(const ImageResult& image, const std::string& numeric,
                            const std::string& aw, bool saturated) {
  for (const auto& c : image.cases)
    if (c.kind == "step" && c.numeric == numeric && c.aw == aw && c.saturated == saturated)
      return &c;
  return nullptr;
}

}  // namespace

nlohmann::json harmonic_steps(const std::vector<ImageResult>& images, double loop_rate_hz,
                              double budget_clock_hz, std::ostream& table) {
  nlohmann::json rows = nlohmann::json::array();
  const double budget_cycles = budget_clock_hz / loop_rate_hz;
  for (const auto& image : images) {
    for (const std::string numeric : {"f32", "q31"}) {
      // The image runs the multi-mode designs in float32 on the FPU core only.
      if (step_case(image, numeric, "robust-m3", false) == nullptr) continue;
      std::uint64_t previous = 0;
      int previous_modes = 0;
      for (const int modes : {1, 3, 5}) {
        const std::string aw = modes == 1 ? "robust" : "robust-m" + std::to_string(modes);
        const CaseResult* unsat = step_case(image, numeric, aw, false);
        const CaseResult* sat = step_case(image, numeric, aw, true);
        if (unsat == nullptr || sat == nullptr) break;
        const std::uint64_t cycles = std::max(unsat->cycles, sat->cycles);
        rows.push_back(
            {{"target", image.spec.target},
             {"numeric", numeric},
             {"internal_model_pairs", modes},
             {"instructions_per_step", unsat->instructions},
             {"instructions_per_step_saturated", sat->instructions},
             {"constant_instruction_count", unsat->instructions == sat->instructions},
             {"saturated_case_saturated", sat->output_saturated},
             {"unsaturated_case_unsaturated", !unsat->output_saturated},
             {"added_instructions", modes == 1 ? 0
                                               : static_cast<long long>(unsat->instructions) -
                                                     static_cast<long long>(previous)},
             {"instructions_per_added_pair",
              modes == 1
                  ? 0.0
                  : (static_cast<double>(unsat->instructions) - static_cast<double>(previous)) /
                        (modes - previous_modes)},
             {"est_cycles_per_step", cycles},
             {"budget_pct_at_170mhz", 100.0 * static_cast<double>(cycles) / budget_cycles}});
        previous = unsat->instructions;
        previous_modes = modes;
      }
    }
  }
  if (rows.empty()) return rows;
  table << "\nrobust step per internal-model pairs (1: the benchmarked design; 3: "
           "paper-50hz-harmonic-123 {1, 2, 3}; 5: paper-50hz-harmonic {1, 3, 5, 7, 9}):\n";
  for (const auto& row : rows) {
    table << "  " << std::left << std::setw(11) << row["target"].get<std::string>() << std::setw(5)
          << row["numeric"].get<std::string>() << std::right
          << row["internal_model_pairs"].get<int>() << " pairs " << std::setw(6)
          << row["instructions_per_step"].get<std::uint64_t>() << " instructions ("
          << row["instructions_per_step_saturated"].get<std::uint64_t>() << " saturated, +"
          << row["added_instructions"].get<long long>() << ", " << std::setprecision(3)
          << row["instructions_per_added_pair"].get<double>() << " per added pair), "
          << row["est_cycles_per_step"].get<std::uint64_t>() << " cycles, " << std::fixed
          << std::setprecision(2) << row["budget_pct_at_170mhz"].get<double>()
          << " % of the period at 170 MHz\n";
    table.unsetf(std::ios::fixed);
  }
  return rows;
}

}  // namespace nanoservo::bench_target
