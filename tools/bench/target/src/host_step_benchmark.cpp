#include "nanoservo/bench_target/host_step_benchmark.hpp"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/testing/bench_controllers.hpp"

namespace nanoservo::bench_target {

namespace {

class CollectingReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred) continue;
      results[run.run_name.function_name] = run.GetAdjustedRealTime();  // ns (default unit)
    }
  }
  std::map<std::string, double> results;
};

template <class Format, class Coefficients>
void step_benchmark(benchmark::State& state, const Coefficients& coefficients,
                    AntiwindupMode mode) {
  TrackingController<Format> controller;
  if (controller.configure(coefficients) != ConfigureStatus::kOk) {
    state.SkipWithError("the bench controller is rejected");
    return;
  }
  controller.set_mode(mode);
  using Sample = typename Format::Sample;
  // A slow sweep of small errors, so the loop stays unsaturated and finite.
  std::uint32_t n = 0;
  for (auto _ : state) {
    Sample r{};
    Sample y{};
    if constexpr (std::same_as<Sample, float>) {
      r = 0.01F * static_cast<float>(n & 15U);
      y = 0.0F;
    } else {
      r = static_cast<std::int32_t>((n & 15U) * 10000U);
      y = 0;
    }
    benchmark::DoNotOptimize(controller.step(r, y));
    ++n;
  }
}

}  // namespace

std::map<std::string, double> host_ns_per_step(double min_time_seconds) {
  const std::pair<const char*, AntiwindupMode> modes[] = {
      {"none", AntiwindupMode::kNone},
      {"wp", AntiwindupMode::kWestonPostlethwaite},
      {"robust", AntiwindupMode::kRobust}};
  benchmark::ClearRegisteredBenchmarks();
  for (const auto& [name, mode] : modes) {
    const AntiwindupMode m = mode;
    benchmark::RegisterBenchmark((std::string("f32/") + name).c_str(), [m](benchmark::State& s) {
      step_benchmark<F32>(s, bench::kBenchControllerF32, m);
    })->MinTime(min_time_seconds);
    benchmark::RegisterBenchmark((std::string("q31/") + name).c_str(), [m](benchmark::State& s) {
      step_benchmark<Q31>(s, bench::kBenchControllerQ31, m);
    })->MinTime(min_time_seconds);
  }
  CollectingReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  return reporter.results;
}

}  // namespace nanoservo::bench_target
