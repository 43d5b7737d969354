// Runs N steps of the representative 12-section robust-AW controller inside one noinline
// function, so callgrind (--toggle-collect=measure_*_steps) counts exactly those instructions
// (controller steps only: the closed loop is recorded first and replayed). Usage: step_cost_driver
// f32|q31 saturated|linear [steps] Prints the number of steps in which the actuator saturated.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/testing/representative_design.hpp"

using nanoservo::testing::PlantStub;

// Pass 1 (not measured): closed loop with the plant stub, recording the measurements y.
template <class Format, class ToSample, class ToVolts>
std::vector<typename Format::Sample> record_measurements(
    nanoservo::TrackingController<Format>& c, const std::vector<typename Format::Sample>& r,
    ToSample to_sample, ToVolts to_volts) {
  PlantStub plant;
  std::vector<typename Format::Sample> y(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const long double y_um = plant.output();
    y[i] = to_sample(y_um);
    plant.commit(y_um, to_volts(c.step(r[i], y[i])));
  }
  return y;
}

// Pass 2 (measured): the same inputs replayed into a freshly configured controller give the
// same trajectory, and only controller steps execute. extern "C", noinline and noclone: one
// exactly named function per format for --toggle-collect.
extern "C" __attribute__((noinline, noclone)) unsigned measure_f32_steps(
    nanoservo::TrackingController<nanoservo::F32>& c, const float* r, const float* y,
    std::size_t n) {
  unsigned saturated = 0;
  for (std::size_t i = 0; i < n; ++i) {
    (void)c.step(r[i], y[i]);
    saturated += static_cast<unsigned>(c.signals().u_tilde != 0.0F);
  }
  return saturated;
}

extern "C" __attribute__((noinline, noclone)) unsigned measure_q31_steps(
    nanoservo::TrackingController<nanoservo::Q31>& c, const std::int32_t* r, const std::int32_t* y,
    std::size_t n) {
  unsigned saturated = 0;
  for (std::size_t i = 0; i < n; ++i) {
    (void)c.step(r[i], y[i]);
    saturated += static_cast<unsigned>(c.signals().u_tilde != 0);
  }
  return saturated;
}

template <class Format, class Coefficients, class ToSample, class ToVolts, class Measure>
int run(const Coefficients& coefficients, std::size_t steps, ToSample to_sample, ToVolts to_volts,
        Measure measure) {
  static nanoservo::TrackingController<Format> c;
  if (c.configure(coefficients) != nanoservo::ConfigureStatus::kOk) return 3;
  std::vector<typename Format::Sample> r(steps);
  for (std::size_t n = 0; n < steps; ++n) r[n] = to_sample(nanoservo::testing::reference_um(n));
  const auto y = record_measurements(c, r, to_sample, to_volts);
  c.reset();
  if (c.configure(coefficients) != nanoservo::ConfigureStatus::kOk) return 3;
  const unsigned count = measure(c, r.data(), y.data(), steps);
  std::printf("saturated_steps %u of %zu\n", count, steps);
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s f32|q31 saturated|linear [steps]\n", argv[0]);
    return 2;
  }
  const bool q31 = std::strcmp(argv[1], "q31") == 0;
  const bool saturated = std::strcmp(argv[2], "saturated") == 0;
  const std::size_t steps = argc > 3 ? std::strtoul(argv[3], nullptr, 10) : 2000;
  // σ2 = 5 V saturates the 50 + 45 µm sinusoid (needs ~5.9 V); [-30, 30] V never does.
  const float sigma1 = saturated ? 0.0F : -30.0F;
  const float sigma2 = saturated ? 5.0F : 30.0F;
  constexpr long double kQ31 = 2147483648.0L;
  if (q31) {
    return run<nanoservo::Q31>(
        nanoservo::testing::representative_q31(sigma1, sigma2), steps,
        [](long double um) {
          return static_cast<std::int32_t>(um / nanoservo::testing::kPositionFs * kQ31);
        },
        [](std::int32_t v) { return v / kQ31 * nanoservo::testing::kVoltageFs; },
        measure_q31_steps);
  }
  return run<nanoservo::F32>(
      nanoservo::testing::representative_f32(sigma1, sigma2), steps,
      [](long double um) { return static_cast<float>(um); },
      [](float v) { return static_cast<long double>(v); }, measure_f32_steps);
}
