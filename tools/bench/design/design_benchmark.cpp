// The whole design (< 2 s on a 2-core machine, tools/design/README.md, "Acceptance bounds"), and
// its main stages.
#include <benchmark/benchmark.h>

#include "nanoservo/design/model/pipeline.hpp"

namespace {

using namespace nanoservo::design::model;

DesignSpec spec_for(const char* file) {
  return parse_design_file(std::string(NANOSERVO_DESIGNS_DIR) + "/" + file);
}

void BM_WholeDesign(benchmark::State& state, const char* file) {
  const DesignSpec spec = spec_for(file);
  for (auto _ : state) {
    DesignResult r = run_design(spec);
    benchmark::DoNotOptimize(r.loop.max_pole_radius);
  }
}
BENCHMARK_CAPTURE(BM_WholeDesign, paper_50hz, "paper-50hz.toml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_WholeDesign, paper_5hz, "paper-5hz.toml")->Unit(benchmark::kMillisecond);

void BM_Antiwindup(benchmark::State& state) {
  const DesignSpec spec = spec_for("paper-50hz.toml");
  const ContinuousDesign d = make_continuous_design(spec);
  for (auto _ : state) {
    AntiwindupDesign aw = design_antiwindup(spec, d);
    benchmark::DoNotOptimize(aw.gamma);
  }
}
BENCHMARK(BM_Antiwindup)->Unit(benchmark::kMillisecond);

void BM_Stabilizer(benchmark::State& state) {
  const DesignSpec spec = spec_for("paper-50hz.toml");
  const ContinuousDesign d = make_continuous_design(spec);
  const DiscreteDesign dd = discretize(spec, d, design_antiwindup(spec, d));
  for (auto _ : state) {
    StabilizerResult k = design_stabilizer(spec, d, dd);
    benchmark::DoNotOptimize(k.gamma);
  }
}
BENCHMARK(BM_Stabilizer)->Unit(benchmark::kMillisecond);

void BM_Robustness(benchmark::State& state) {
  const DesignSpec spec = spec_for("paper-50hz.toml");
  const ContinuousDesign d = make_continuous_design(spec);
  const DiscreteDesign dd = discretize(spec, d, design_antiwindup(spec, d));
  const StabilizerResult k = design_stabilizer(spec, d, dd);
  for (auto _ : state) {
    RobustnessFigures r = analyze_robustness(spec, k.discrete, dd);
    benchmark::DoNotOptimize(r.max_stable_load_kg);
  }
}
BENCHMARK(BM_Robustness)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
