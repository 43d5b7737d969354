#include "nanoservo/sim/plant_setup.hpp"

#include <Eigen/Dense>
#include <array>
#include <mutex>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace nanoservo::sim {

DiscreteStageMatrices discretize(const StagePhysics& physics, double sample_time_s, int sub_steps) {
  if (sub_steps < 1 || sub_steps > kMaxSubSteps)
    throw std::invalid_argument("sub_steps out of range");
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("sample time must be positive");
  const StageStateSpace ss = state_space(physics);
  // Columns 3 and 4 of the augmented matrix: the drive v and the hysteresis h.
  Eigen::Matrix<double, 5, 5> augmented = Eigen::Matrix<double, 5, 5>::Zero();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) augmented(r, c) = ss.a[r][c];
    augmented(r, 3) = ss.b[r];
  }
  augmented(2, 4) = -physics.force_per_volt_n_per_v / physics.mass_kg;
  const double ts = sample_time_s / sub_steps;
  const Eigen::Matrix<double, 5, 5> e = (augmented * ts).exp();

  DiscreteStageMatrices m{};
  for (std::size_t r = 0; r < 3; ++r) {
    const auto row = static_cast<Eigen::Index>(r);
    for (std::size_t c = 0; c < 3; ++c) m.phi[r][c] = e(row, static_cast<Eigen::Index>(c));
    m.gamma_v[r] = e(row, 3);
    m.gamma_h[r] = e(row, 4);
  }
  m.phi[0][1] = 0.0;
  m.phi[0][2] = 0.0;
  m.gamma_h[0] = 0.0;
  m.sub_steps = sub_steps;
  m.sample_time_s = sample_time_s;
  return m;
}

BoucWenParameters hysteresis_preset(const std::string& name) {
  BoucWenParameters p{};
  // B = Gamma: NOTES §6's 0.0055 /V for a 0-150 V stage, rescaled to this stage's ~6.9 V
  // full-stroke drive (the amplifier gain is folded into the DAC volts). A sets the width; the
  // values below were chosen by the calibration in tests/sim/hysteresis_test.cpp, which
  // measures the loop width of each preset through the simulated plant.
  constexpr double kShape = 0.12;
  if (name == "paper") {
    p.enabled = true;
    p.a = 0.231;
    p.b = kShape;
    p.gamma = kShape;
  } else if (name == "stress") {
    p.enabled = true;
    p.a = 0.395;
    p.b = kShape;
    p.gamma = kShape;
  } else if (name == "linear") {
    p.enabled = false;
  } else {
    throw std::invalid_argument("unknown stage preset '" + name + "' (paper, stress, linear)");
  }
  return p;
}

namespace {

HysteresisCalibration calibrate_uncached(const BoucWenParameters& hysteresis,
                                         const StagePhysics& physics, double stroke_m) {
  HysteresisCalibration c{};
  c.full_stroke_drive_v = stroke_m / physics.static_gain_m_per_v();
  if (!hysteresis.enabled) return c;
  // Quasi-static cycles 0 -> V -> 0 until the loop is periodic (rate independent: the path in v
  // is all that matters). Record the range of v - h.
  BoucWen bw(hysteresis, 0.0);
  constexpr int kCycles = 12;
  constexpr int kPointsPerSweep = 4000;
  const double dv = c.full_stroke_drive_v / kPointsPerSweep;
  double w_min = 0.0;
  double w_max = 0.0;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    w_min = 1e300;
    w_max = -1e300;
    double v = 0.0;
    for (int dir = 0; dir < 2; ++dir) {
      for (int i = 0; i < kPointsPerSweep; ++i) {
        const double step = dir == 0 ? dv : -dv;
        v += step;
        const double h = bw.advance(step);
        const double w = v - h;
        if (w < w_min) w_min = w;
        if (w > w_max) w_max = w;
      }
    }
  }
  c.gain_compensation = c.full_stroke_drive_v / (w_max - w_min);
  c.h_at_zero_v = bw.h();
  c.zero_offset_m = c.gain_compensation * physics.static_gain_m_per_v() * (0.0 - c.h_at_zero_v);
  return c;
}

}  // namespace

// Every run of a scenario sweep calibrates the same preset again (96 000 Bouc-Wen increments,
// about 2 ms): the inputs are a handful of numbers, so the last few results are kept.
HysteresisCalibration calibrate_hysteresis(const BoucWenParameters& hysteresis,
                                           const StagePhysics& physics, double stroke_m) {
  struct Entry {
    std::array<double, 6> key;
    HysteresisCalibration value;
  };
  // All the result depends on: the Bouc-Wen parameters, the stroke and the static gain.
  const std::array<double, 6> key = {
      hysteresis.enabled ? 1.0 : 0.0, hysteresis.a, hysteresis.b, hysteresis.gamma, stroke_m,
      physics.static_gain_m_per_v()};
  static std::mutex mutex;
  static std::vector<Entry> cache;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const Entry& e : cache) {
      if (e.key == key) return e.value;
    }
  }
  const HysteresisCalibration value = calibrate_uncached(hysteresis, physics, stroke_m);
  const std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 8) cache.erase(cache.begin());
  cache.push_back({key, value});
  return value;
}

StagePhysics calibrated_physics(const StagePhysics& physics, const HysteresisCalibration& c) {
  StagePhysics p = physics;
  p.force_per_volt_n_per_v *= c.gain_compensation;
  return p;
}

PlantSetup homed_identified_stage(const BoucWenParameters& hysteresis, double sample_time_s,
                                  int sub_steps) {
  const HysteresisCalibration cal = calibrate_hysteresis(hysteresis, kIdentifiedPhysics);
  PlantSetup setup;
  setup.matrices =
      discretize(calibrated_physics(kIdentifiedPhysics, cal), sample_time_s, sub_steps);
  setup.hysteresis = hysteresis;
  setup.initial.h = cal.h_at_zero_v;
  setup.initial.x[1] = cal.zero_offset_m;
  setup.encoder.zero_offset_m = cal.zero_offset_m;
  return setup;
}

}  // namespace nanoservo::sim
