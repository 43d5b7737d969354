// identify_truth_check FIT_JSON TOLERANCE STAGE LOAD_G RESONANCE_SCALE DAMPING_SCALE
// [NAME=LOW:HIGH...] The fitted a2, a1, a0, b0 of `nanoservo identify`'s fit.json against the
// simulated stage's true linear part for the same stage options
// (sim::simulated_stage_coefficients): prints each coefficient's relative error and exits 1 if one
// is beyond TOLERANCE (a fraction), 2 on bad arguments. NAME=LOW:HIGH replaces the tolerance of one
// coefficient by a window of its relative error (the hysteretic stage's bias: section "Plant
// identification", "Hysteresis"). A STAGE that ends in .json is another identification's fit.json,
// the reference instead of the simulated stage (the QEMU board's identification against the virtual
// board's); the three scales are then ignored.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "nanoservo/sim/plant_setup.hpp"

int main(int argc, char** argv) {
  if (argc < 7) {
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
  const std::string stage = argv[3];
  const double tolerance = std::stod(argv[2]);
  const nanoservo::sim::StageVariation variation{std::stod(argv[4]), std::stod(argv[5]),
                                                 std::stod(argv[6])};
  nanoservo::stage::StageCoefficients truth;
  if (stage.ends_with(".json")) {
    std::ifstream reference_file(stage);
    const nlohmann::json reference = nlohmann::json::parse(reference_file).at("fitted");
    truth = {reference.at("a2").get<double>(), reference.at("a1").get<double>(),
             reference.at("a0").get<double>(), reference.at("b0").get<double>()};
  } else {
    truth = nanoservo::sim::simulated_stage_coefficients(stage, variation);
  }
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
    double low = -tolerance, high = tolerance;
    for (int i = 7; i < argc; ++i) {
      const std::string window = argv[i];
      if (window.starts_with(std::string(e.name) + "=")) {
        low = std::stod(window.substr(3));
        high = std::stod(window.substr(window.find(':') + 1));
      }
    }
    const bool ok = error >= low && error <= high;
    std::printf(
        "  %s fitted %.6g reference %.6g relative error %+.2e (%s, window %+.3f .. %+.3f)%s\n",
        e.name, fitted, e.value, error, error > 0.0 ? "raised" : "lowered", low, high,
        ok ? "" : "  OUTSIDE THE WINDOW");
    if (!ok) status = 1;
  }
  return status;
}
