// The simulated board's stepped-sine measurement (synthetic_frf.hpp).
#include "synthetic_frf.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include "nanoservo/sim/simulated_plant.hpp"

namespace nanoservo::identify::testing {
namespace {

constexpr double kSampleTime = 5.0e-5;

// As the scenario runner builds it (sim/src/runner/scenario_loop.cpp): calibrated for the
// preset, varied, homed at rest at 0 V.
sim::PlantSetup stage_setup(const sim::StageVariation& v, const SyntheticExcitation& e) {
  sim::PlantSetup setup;
  setup.hysteresis = sim::hysteresis_preset(e.preset);
  const sim::HysteresisCalibration c =
      sim::calibrate_hysteresis(setup.hysteresis, stage::kIdentifiedPhysics);
  setup.matrices = sim::discretize(sim::varied_physics(v, c), kSampleTime, 4);
  setup.initial = sim::rest_state(c);
  setup.encoder.zero_offset_m = c.zero_offset_m;
  setup.encoder.noise_rms_m = e.encoder_noise_rms_m;
  setup.encoder.noise_seed = e.seed;
  return setup;
}

// The board's loop for one tick: the reading at kT, the drive of tick k − 1 over the period.
class DelayedLoop {
 public:
  explicit DelayedLoop(const sim::PlantSetup& setup, double bias_v)
      : plant_(setup),
        actuator_(setup.dac),
        code_(actuator_.volts_to_code(bias_v)),
        resolution_(setup.encoder.resolution_m) {}

  double tick(double u) {
    const double y = plant_.read_encoder().count * resolution_;
    plant_.advance(code_);
    code_ = actuator_.volts_to_code(u);
    return y;
  }

 private:
  sim::SimulatedPlant plant_;
  sim::ActuatorModel actuator_;
  std::uint32_t code_;
  double resolution_;
};

FrfPoint measure_point(DelayedLoop& loop, double target_hz, const SyntheticExcitation& e) {
  const long periods = std::max(1L, std::lround(target_hz * e.block_s));
  const long samples = std::lround(static_cast<double>(periods) / (target_hz * kSampleTime));
  const double w = 2.0 * std::numbers::pi * static_cast<double>(periods) /
                   static_cast<double>(samples);  // rad/sample: whole periods per block
  const long settle = std::lround(e.settle_s / kSampleTime);
  long n = 0;
  for (; n < settle; ++n)
    loop.tick(e.bias_v + e.amplitude_v * std::sin(w * static_cast<double>(n)));
  std::complex<double> u_sum, y_sum;
  std::vector<std::complex<double>> g_blocks;
  for (int b = 0; b < e.blocks; ++b) {
    std::complex<double> ub, yb;
    for (long i = 0; i < samples; ++i, ++n) {
      const double u = e.bias_v + e.amplitude_v * std::sin(w * static_cast<double>(n));
      const double y = loop.tick(u);
      const std::complex<double> r = std::polar(1.0, -w * static_cast<double>(n));
      ub += u * r;
      yb += y * r;
    }
    g_blocks.push_back(yb / ub);
    u_sum += ub;
    y_sum += yb;
  }
  std::complex<double> mean;
  for (const auto& g : g_blocks) mean += g / static_cast<double>(e.blocks);
  double scatter = 0.0;
  for (const auto& g : g_blocks) scatter += std::norm(g - mean);
  FrfPoint p;
  const double total = static_cast<double>(samples) * e.blocks;
  p.frequency_hz = w / (2.0 * std::numbers::pi * kSampleTime);
  p.amplitude_v = e.amplitude_v;
  p.u = 2.0 * u_sum / total;
  p.y = 2.0 * y_sum / total;
  p.g = p.y / p.u;
  p.g_sigma = std::sqrt(scatter / (e.blocks * (e.blocks - 1.0)));
  p.periods = periods * e.blocks;
  return p;
}

}  // namespace

FrfData synthetic_frf(const sim::StageVariation& v, const SyntheticExcitation& e) {
  FrfData data;
  data.comments = {
      "synthetic: the simulator's " + e.preset + " stage, load " + std::to_string(v.load_g) +
          " g, resonance x" + std::to_string(v.resonance_scale) + ", damping x" +
          std::to_string(v.damping_scale),
      "excitation: " + std::to_string(e.points) + " points " + std::to_string(e.first_hz) + ".." +
          std::to_string(e.last_hz) + " Hz, bias " + std::to_string(e.bias_v) + " V, amplitude " +
          std::to_string(e.amplitude_v) + " V"};
  DelayedLoop loop(stage_setup(v, e), e.bias_v);
  for (int k = 0; k < e.points; ++k) {
    const double f =
        e.first_hz * std::pow(e.last_hz / e.first_hz, k / static_cast<double>(e.points - 1));
    data.points.push_back(measure_point(loop, f, e));
  }
  return data;
}

}  // namespace nanoservo::identify::testing
