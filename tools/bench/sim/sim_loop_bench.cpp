// Throughput of the whole simulated closed loop (>= 500x real time, <= 100 ns per simulated
// 20 kHz sample, trace writing off; tools/design/README.md, "Acceptance bounds"):
// ServoApp<SimBoard, Format> with the firmware's step, the stage with Bouc-Wen hysteresis, DAC and
// encoder model with noise.
//   build/<dir>/bin/sim_loop_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
//
// The controller: the generated paper_50hz design when this build has it (--controller DIR
// via NANOSERVO_BENCH_CONTROLLER=DIR/controller.bin), else the firmware kernels' representative
// 12-section robust-AW controller (tests/testing, representative_design.hpp), whose cost equals a
// real design's with the same section kinds. BM_ClosedLoop runs the app with run-time cascades (any
// layout); BM_ClosedLoopFixedLayout the app built for the generated design's layout, which is what
// `nanoservo sim` runs for a controller of that shape (fixed_layout_app.hpp). The counters report
// whether the supervisor was still tracking at the end, so a run that faulted (and stopped running
// the controller) is visible. Instruction counts per stage: sim_loop_profile under callgrind.
#include <benchmark/benchmark.h>

#include "closed_loop_fixture.hpp"
#include "fixed_layout_app.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "run.hpp"

namespace nanoservo::sim {
namespace {

double sub_step_share(const SimulatedPlant& plant, const benchmark::State& state) {
  return static_cast<double>(plant.stage().sub_step_samples()) /
         static_cast<double>(state.iterations());
}

// The plant alone: one sample of the stage of (31) with Bouc-Wen hysteresis (the one-sample
// form (FS-1), the RK4 sub-step path in the samples where h crosses zero; discrete_stage.hpp),
// DAC and encoder with noise, driven by the open-loop 50 Hz full-stroke command (one period of
// DAC codes). sub_step_share is the fraction of the samples that took the sub-step path.
void BM_PlantSample(benchmark::State& state) {
  SimulatedPlant plant(bench::paper_stage());
  const std::vector<std::uint32_t> codes = bench::full_stroke_50hz_codes();
  std::size_t i = 0;
  for (auto _ : state) {
    const app::EncoderSample s = plant.read_encoder();
    benchmark::DoNotOptimize(s);
    plant.advance(codes[i]);
    i = i + 1 == codes.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sub_step_share"] = sub_step_share(plant, state);
}
BENCHMARK(BM_PlantSample);

// The drive of the first version of this benchmark: the code alternating by 100 LSB (1 mV)
// every sample. After about 27 s of it Bouc-Wen ratchets h into an orbit around zero where h
// changes sign in every sample (measured with the plant before (31)), so each sample took the
// sub-step path of the stage (discrete_stage.hpp). With the stage of (31) 62 % of the samples
// do (sub_step_share). Kept to show that worst case; no closed loop behaves like it.
void BM_PlantSampleAlternating(benchmark::State& state) {
  SimulatedPlant plant(bench::paper_stage());
  std::uint32_t code = 300000;
  for (auto _ : state) {
    const app::EncoderSample s = plant.read_encoder();
    benchmark::DoNotOptimize(s);
    plant.advance(code);
    code = code == 300000 ? 300100 : 300000;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sub_step_share"] = sub_step_share(plant, state);
}
BENCHMARK(BM_PlantSampleAlternating);

template <class App, DacLatch kLatch = DacLatch::kAtTick>
void closed_loop(benchmark::State& state) {
  const ControllerSet set = bench::bench_controller();
  bench::ClosedLoop<App, kLatch> loop;
  if (!loop.start(set, static_cast<AntiwindupMode>(state.range(0)))) {
    state.SkipWithError("ServoApp set-up failed (a fixed layout needs the generated design)");
    return;
  }
  for (auto _ : state) loop.step();
  state.SetItemsProcessed(state.iterations());
  state.counters["tracking_at_end"] = loop.tracking() ? 1.0 : 0.0;
  state.counters["real_time_x"] = benchmark::Counter(
      static_cast<double>(state.iterations()) / static_cast<double>(kControlRateHz),
      benchmark::Counter::kIsRate);
  state.SetLabel(set.origin);
}

template <class Format>
void BM_ClosedLoop(benchmark::State& state) {
  closed_loop<AnyLayoutApp<Format>>(state);
}
template <class Format>
void BM_ClosedLoopFixedLayout(benchmark::State& state) {
  closed_loop<FixedLayoutApp<Format>>(state);
}
BENCHMARK_TEMPLATE(BM_ClosedLoop, F32)->Arg(0)->Arg(1)->Arg(2)->ArgName("aw");
BENCHMARK_TEMPLATE(BM_ClosedLoop, Q31)->Arg(0)->Arg(1)->Arg(2)->ArgName("aw");
BENCHMARK_TEMPLATE(BM_ClosedLoopFixedLayout, F32)->Arg(0)->Arg(1)->Arg(2)->ArgName("aw");
BENCHMARK_TEMPLATE(BM_ClosedLoopFixedLayout, Q31)->Arg(0)->Arg(1)->Arg(2)->ArgName("aw");

// BM_ClosedLoopFixedLayout with the plant stepped after the firmware step (the board's
// kByFirmware latch; same results). A filter that matches both,
// e.g. 'BM_ClosedLoopFixedLayout(PlantAfterStep)?<' with --benchmark_min_time=0.1, runs the two
// orders back to back in one process: on this VM, whose speed changes every few seconds, that
// pairs them better than alternating binaries does (sim/README.md, "Throughput").
template <class Format>
void BM_ClosedLoopFixedLayoutPlantAfterStep(benchmark::State& state) {
  closed_loop<FixedLayoutApp<Format>, DacLatch::kByFirmware>(state);
}
BENCHMARK_TEMPLATE(BM_ClosedLoopFixedLayoutPlantAfterStep, F32)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("aw");
BENCHMARK_TEMPLATE(BM_ClosedLoopFixedLayoutPlantAfterStep, Q31)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("aw");

// Two independent closed loops (robust AW, fixed layout), one sample of each per iteration. A
// time per iteration near BM_ClosedLoopFixedLayout's would mean that one loop is bound by its
// serial dependency chain (controller, plant, encoder, controller, ...) and leaves the core
// idle; near twice it means that the loop is bound by the instructions it executes, so that
// callgrind's Ir per sample is the figure to reduce (sim/README.md, Throughput).
template <class Format>
void BM_ClosedLoopPairFixedLayout(benchmark::State& state) {
  const ControllerSet set = bench::bench_controller();
  bench::ClosedLoop<FixedLayoutApp<Format>> a;
  bench::ClosedLoop<FixedLayoutApp<Format>> b;
  if (!a.start(set, AntiwindupMode::kRobust) || !b.start(set, AntiwindupMode::kRobust)) {
    state.SkipWithError("set-up");
    return;
  }
  for (auto _ : state) {
    a.step();
    b.step();
  }
  state.SetItemsProcessed(2 * state.iterations());
  state.counters["tracking_at_end"] = a.tracking() && b.tracking() ? 1.0 : 0.0;
}
BENCHMARK_TEMPLATE(BM_ClosedLoopPairFixedLayout, F32);
BENCHMARK_TEMPLATE(BM_ClosedLoopPairFixedLayout, Q31);

// The runner as `nanoservo sim` runs it (metrics on, trace off): table1-50hz, 2 s simulated.
void BM_RunScenario(benchmark::State& state) {
  const ControllerSet set = bench::bench_controller();
  const Scenario scenario = load_scenario("table1-50hz");
  RunRequest request;
  request.keep_trace = false;
  request.numeric = state.range(0) == 0 ? "f32" : "q31";
  double samples = 0.0;
  for (auto _ : state) {
    const RunResult r = run_case(scenario, scenario_cases(scenario).front(), request, set);
    samples += static_cast<double>(r.metrics.samples);
  }
  // Simulated samples per second of CPU time; ns_per_sample follows from it.
  state.counters["samples_per_s"] = benchmark::Counter(samples, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RunScenario)->Arg(0)->Arg(1)->ArgName("q31")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace nanoservo::sim

BENCHMARK_MAIN();
