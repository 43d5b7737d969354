// identify_truth_check FIT_JSON TOLERANCE STAGE LOAD_G RESONANCE_SCALE DAMPING_SCALE
// The fitted a2, a1, a0, b0 of `nanoservo identify`'s fit.json against the simulated stage's
// true linear part for the same stage options (sim::simulated_stage_coefficients): prints each
// coefficient's relative error and exits 1 if one is beyond TOLERANCE (a fraction), 2 on bad
// arguments.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "nanoservo/sim/plant_setup.hpp"

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr,
                 "usage: identify_truth_check FIT_JSON TOLERANCE STAGE LOAD_G RESONANCE_SCALE "
                 "DAMPING_SCALE\n");
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "identify_truth_check: cannot read %s\n", argv[1]);
    return 2;
  }
  const nlohmann::json fit = nlohmann::json::parse(in);
  const double tolerance = std::stod(argv[2]);
  const nanoservo::sim::StageVariation variation{std::stod(argv[4]), std::stod(argv[5]),
                                                 std::stod(argv[6])};
  const auto truth = nanoservo::sim::simulated_stage_coefficients(argv[3], variation);
  const struct {
    const char* name;
    double value;
  } expected[] = {{"a2", truth.a2}, {"a1", truth.a1}, {"a0", truth.a0}, {"b0", truth.b0}};
  int status = 0;
  std::printf("stage %s, load %s g, resonance x%s, damping x%s (tolerance %.2f %%)\n", argv[3],
              argv[4], argv[5], argv[6], 100.0 * tolerance);
  for (const auto& e : expected) {
    const double fitted = fit.at("fitted").at(e.name).get<double>();
    const double error = fitted / e.value - 1.0;
    const bool ok = std::abs(error) <= tolerance;
    std::printf("  %s fitted %.6g true %.6g error %+.3f %%%s\n", e.name, fitted, e.value,
                100.0 * error, ok ? "" : "  BEYOND TOLERANCE");
    if (!ok) status = 1;
  }
  return status;
}
