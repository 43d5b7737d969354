// Cost of one Fig. 3 controller step on the host: float32 and Q31 TrackingController and a
// straightforward double-precision implementation, same representative 12-section robust-AW
// controller (nanoservo/testing/representative_design.hpp), same inputs, one run.
// Inputs are a recorded closed-loop trajectory of 4000 samples (50 Hz, saturating at 5 V) that
// the benchmark replays cyclically, so saturation is active in part of the steps.
// Instructions per step: ctest firmware.constant_time_* (callgrind) prints them.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/testing/representative_design.hpp"

namespace {

using namespace nanoservo;

constexpr std::size_t kTrajectory = 4000;
constexpr float kSigma2 = 5.0F;

struct Trajectory {
  std::vector<double> r_um, y_um;
};

// Records r and y from the float32 controller in closed loop with the plant stub.
const Trajectory& trajectory() {
  static const Trajectory t = [] {
    Trajectory out;
    TrackingController<F32> c;
    if (c.configure(testing::representative_f32(0.0F, kSigma2)) != ConfigureStatus::kOk) {
      throw std::logic_error("firmware_step_bench: the representative f32 design is rejected");
    }
    testing::PlantStub plant;
    for (std::size_t n = 0; n < kTrajectory; ++n) {
      const long double y = plant.output();
      out.r_um.push_back(testing::reference_um(n + 2000));
      out.y_um.push_back(static_cast<double>(y));
      plant.commit(y, c.step(static_cast<float>(out.r_um.back()), static_cast<float>(y)));
    }
    return out;
  }();
  return t;
}

void BM_StepF32(benchmark::State& state) {
  const Trajectory& t = trajectory();
  std::vector<float> r(t.r_um.begin(), t.r_um.end()), y(t.y_um.begin(), t.y_um.end());
  TrackingController<F32> c;
  if (c.configure(testing::representative_f32(0.0F, kSigma2)) != ConfigureStatus::kOk) {
    state.SkipWithError("the representative f32 design is rejected");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(r[i], y[i]));
    i = i + 1 == kTrajectory ? 0 : i + 1;
  }
}

void BM_StepQ31(benchmark::State& state) {
  const Trajectory& t = trajectory();
  auto to_q31 = [](double um) {
    return static_cast<std::int32_t>(um / testing::kPositionFs * 2147483648.0);
  };
  std::vector<std::int32_t> r, y;
  for (std::size_t n = 0; n < kTrajectory; ++n) {
    r.push_back(to_q31(t.r_um[n]));
    y.push_back(to_q31(t.y_um[n]));
  }
  TrackingController<Q31> c;
  if (c.configure(testing::representative_q31(0.0F, kSigma2)) != ConfigureStatus::kOk) {
    state.SkipWithError("the representative q31 design is rejected");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(r[i], y[i]));
    i = i + 1 == kTrajectory ? 0 : i + 1;
  }
}

void BM_StepDoubleReference(benchmark::State& state) {
  const Trajectory& t = trajectory();
  testing::DoubleReferenceController c(testing::representative_design(), 0.0, kSigma2);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(t.r_um[i], t.y_um[i]));
    i = i + 1 == kTrajectory ? 0 : i + 1;
  }
}

BENCHMARK(BM_StepF32);
BENCHMARK(BM_StepQ31);
BENCHMARK(BM_StepDoubleReference);

}  // namespace

BENCHMARK_MAIN();
