// The plant fit of `nanoservo identify` on 40 points (< 0.1 s, tools/design/README.md, "Plant
// identification"): the paper stage's exact sampled response, 20 Hz..5 kHz, with an error of
// the lock-in's size (5e-11 m/V, as the simulated board's 0.3 nm encoder noise gives at 0.5 V).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>

#include "nanoservo/identify/fit/plant_fit.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace {

using namespace nanoservo::identify;

FrfData forty_points() {
  const auto s = nanoservo::stage::kIdentifiedStage;
  const PlantCoefficients truth{{s.a0, s.a1, s.a2}, {s.b0}};
  std::vector<double> omega;
  for (int k = 0; k < 40; ++k)
    omega.push_back(2.0 * std::numbers::pi * 20.0 * std::pow(250.0, k / 39.0));
  const Eigen::VectorXcd h = sampled_response(truth, SamplingModel{}, omega);
  std::mt19937_64 random(17);
  std::normal_distribution<double> noise(0.0, 5e-11 / std::numbers::sqrt2);
  FrfData data;
  for (std::size_t k = 0; k < omega.size(); ++k) {
    FrfPoint p;
    p.frequency_hz = omega[k] / (2.0 * std::numbers::pi);
    p.amplitude_v = 0.5;
    p.u = 0.5;
    p.g = h(static_cast<Eigen::Index>(k)) + Complex(noise(random), noise(random));
    p.y = p.g * p.u;
    p.g_sigma = 5e-11;
    p.periods = 16;
    data.points.push_back(p);
  }
  return data;
}

void BM_FitPlant40Points(benchmark::State& state) {
  const FrfData data = forty_points();
  for (auto _ : state) {
    PlantFit fit = fit_plant(data, FitOptions{});
    benchmark::DoNotOptimize(fit.cost);
  }
}
BENCHMARK(BM_FitPlant40Points)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
