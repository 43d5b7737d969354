#include "nanoservo/sim/plant_setup.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <mutex>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

namespace nanoservo::sim {

namespace {

using Matrix = Eigen::MatrixXd;

// e^M through the similar matrix diag(1/scale) M diag(scale), whose states are all of order one
// (metres over the static gain, velocities times T as well): the mechanics rows hold entries of
// 1e2 next to 1e-5 in SI units, and scaling and squaring would otherwise lose about six digits of
// the 1e-5 m positions to the 1 V electrical states.
Matrix scaled_exp(const Matrix& m, const Eigen::VectorXd& scale) {
  const Matrix similar = scale.cwiseInverse().asDiagonal() * m * scale.asDiagonal();
  return scale.asDiagonal() * similar.exp() * scale.cwiseInverse().asDiagonal();
}

// The linear system behind (FS-1) for a fixed hysteresis slope g (discrete_stage.hpp), times T:
// states {1, phi, phi^2, c, m_phi (x_o, x_o'), m_c (x_o, x_o')}, started from {1, 0, ...}.
constexpr int kSlopeStates = 8;

Matrix slope_system(const stage::StageStateSpace& ss, double pe, double g, double ts) {
  Matrix m = Matrix::Zero(kSlopeStates, kSlopeStates);
  const double alpha = pe * (1.0 + g);
  m(1, 0) = pe;
  m(1, 1) = -alpha;
  m(2, 1) = 2.0 * pe;
  m(2, 2) = -2.0 * alpha;
  m(3, 2) = pe;
  m(3, 3) = -alpha;
  for (const int base : {4, 6}) {  // the mechanics driven by phi (row 1) and by c (row 3)
    const int input = base == 4 ? 1 : 3;
    m(base, base + 1) = 1.0;
    m(base + 1, input) = ss.a[2][0];
    m(base + 1, base) = ss.a[2][1];
    m(base + 1, base + 1) = ss.a[2][2];
  }
  return m * ts;
}

// d/dg of slope_system: alpha = p_e (1 + g) is its only g.
Matrix slope_system_derivative(double pe, double ts) {
  Matrix m = Matrix::Zero(kSlopeStates, kSlopeStates);
  m(1, 1) = -pe;
  m(2, 2) = -2.0 * pe;
  m(3, 3) = -pe;
  return m * ts;
}

}  // namespace

DiscreteStageMatrices discretize(const stage::StagePhysics& physics, double sample_time_s,
                                 int sub_steps) {
  if (sub_steps < 1 || sub_steps > kMaxSubSteps)
    throw std::invalid_argument("sub_steps out of range");
  if (!(sample_time_s > 0.0)) throw std::invalid_argument("sample time must be positive");
  const stage::StageStateSpace ss = stage::state_space(physics);
  DiscreteStageMatrices m{};
  for (std::size_t r = 0; r < 3; ++r) {
    for (std::size_t c = 0; c < 3; ++c) m.a[r][c] = ss.a[r][c];
    m.b[r] = ss.b[r];
  }
  // Whole-sample ZOH, h = 0: one exponential of [[A, B], [0, 0]] T.
  const double gain = physics.static_gain_m_per_v();
  const double ts = sample_time_s;
  Matrix augmented = Matrix::Zero(4, 4);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) augmented(r, c) = ss.a[r][c];
    augmented(r, 3) = ss.b[r];
  }
  const Matrix e = scaled_exp(augmented * ts, Eigen::Vector4d(1.0, gain, gain / ts, 1.0));
  for (std::size_t r = 0; r < 3; ++r) {
    const auto row = static_cast<Eigen::Index>(r);
    for (std::size_t c = 0; c < 3; ++c) m.phi[r][c] = e(row, static_cast<Eigen::Index>(c));
    m.gamma_v[r] = e(row, 3);
  }
  m.phi[0][1] = 0.0;  // the electrical pole does not see the mechanics
  m.phi[0][2] = 0.0;

  // q: the mechanics alone with v_p held, [[A_m, b_m], [0, 0]] T.
  Matrix held = Matrix::Zero(3, 3);
  held(0, 1) = 1.0;
  held(1, 0) = ss.a[2][1];
  held(1, 1) = ss.a[2][2];
  held(1, 2) = ss.a[2][0];
  const Matrix eh = scaled_exp(held * ts, Eigen::Vector3d(gain, gain / ts, 1.0));
  m.mech_from_held_vp = {eh(0, 2), eh(1, 2)};

  // The Taylor coefficients of exp((X + t Y)) in t, X at the centre slope and Y = half width
  // times d/dg: the exponential of the block bidiagonal matrix with X on the diagonal and Y
  // above it holds the j-th coefficient in its block (0, j) (the matrix represents X + t Y over
  // the truncated power series in t).
  const double pe = physics.electrical_pole_rad_s;
  const Matrix x = slope_system(ss, pe, kSlopeCenter, sample_time_s);
  const Matrix y = kSlopeHalfWidth * slope_system_derivative(pe, sample_time_s);
  const int n = kSlopeStates;
  Matrix block = Matrix::Zero(n * kSlopeTerms, n * kSlopeTerms);
  for (int j = 0; j < kSlopeTerms; ++j) {
    block.block(j * n, j * n, n, n) = x;
    if (j + 1 < kSlopeTerms) block.block(j * n, (j + 1) * n, n, n) = y;
  }
  Eigen::VectorXd scale(n * kSlopeTerms);
  for (int j = 0; j < kSlopeTerms; ++j) {
    scale.segment(j * n, n) << 1.0, 1.0, 1.0, 1.0, gain, gain / ts, gain, gain / ts;
  }
  const Matrix series = scaled_exp(block, scale);
  constexpr std::array<int, kSlopeLanes> kLaneRows = {1, 3, 4, 5, 6, 7};
  for (int j = 0; j < kSlopeTerms; ++j) {
    for (std::size_t lane = 0; lane < kLaneRows.size(); ++lane) {
      m.slope_series[static_cast<std::size_t>(j)][lane] = series(kLaneRows[lane], j * n);
    }
  }
  m.sub_steps = sub_steps;
  m.sample_time_s = sample_time_s;
  return m;
}

BoucWenParameters hysteresis_preset(const std::string& name) {
  BoucWenParameters p{};
  // B = Gamma = 0.24 /V; A sets the width. With h ahead of the electrical pole, (31), the loop
  // width saturates as A grows for a small B (B = Gamma = 0.12 /V cannot reach 6 %: 5.85 % at
  // A = 0.8; tools/design/README.md, "Bouc-Wen placement"),
  // so B and Gamma are twice that. A was chosen by the calibration in
  // tests/sim/hysteresis_test.cpp, which measures the loop width of each preset through the
  // simulated plant.
  constexpr double kShape = 0.24;
  if (name == "paper") {
    p.enabled = true;
    p.a = 0.215;
    p.b = kShape;
    p.gamma = kShape;
  } else if (name == "stress") {
    p.enabled = true;
    p.a = 0.67;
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
                                         const stage::StagePhysics& physics, double stroke_m) {
  HysteresisCalibration c{};
  c.full_stroke_drive_v = stroke_m / physics.static_gain_m_per_v();
  if (!hysteresis.enabled) return c;
  // Quasi-static cycles 0 -> V -> 0 until the loop is periodic (rate independent: the path in v
  // is all that matters). At rest (31) gives v_p = v - h(v_p): each drive increment dv moves
  // v_p by the root x of x + h(x) - h = dv, found by Newton (the left side rises with slope
  // 1 + dh/dv_p >= 1). Record the range of v_p, which the mechanics follow statically.
  BoucWen bw(hysteresis, 0.0);
  constexpr int kCycles = 12;
  constexpr int kPointsPerSweep = 4000;
  const double dv = c.full_stroke_drive_v / kPointsPerSweep;
  double vp = 0.0;
  double w_min = 0.0;
  double w_max = 0.0;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    w_min = 1e300;
    w_max = -1e300;
    for (int dir = 0; dir < 2; ++dir) {
      const double step = dir == 0 ? dv : -dv;
      for (int i = 0; i < kPointsPerSweep; ++i) {
        const double h0 = bw.h();
        double x = step / (1.0 + hysteresis.a);
        for (int iteration = 0; iteration < 8; ++iteration) {
          BoucWen trial = bw;
          const double h1 = trial.advance(x);
          x -= (x + (h1 - h0) - step) / (1.0 + trial.slope(h1, x < 0.0 ? -1.0 : 1.0));
        }
        bw.advance(x);
        vp += x;
        w_min = std::min(w_min, vp);
        w_max = std::max(w_max, vp);
      }
    }
  }
  c.gain_compensation = c.full_stroke_drive_v / (w_max - w_min);
  c.h_at_zero_v = bw.h();
  c.vp_at_zero_v = vp;
  c.zero_offset_m = c.gain_compensation * physics.static_gain_m_per_v() * vp;
  return c;
}

}  // namespace

// Every run of a scenario sweep calibrates the same preset again (96 000 Bouc-Wen increments,
// about 2 ms): the inputs are a handful of numbers, so the last few results are kept.
HysteresisCalibration calibrate_hysteresis(const BoucWenParameters& hysteresis,
                                           const stage::StagePhysics& physics, double stroke_m) {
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

StageState rest_state(const HysteresisCalibration& c) {
  StageState s{};
  s.x[0] = c.vp_at_zero_v;
  s.x[1] = c.zero_offset_m;
  s.h = c.h_at_zero_v;
  return s;
}

stage::StagePhysics calibrated_physics(const stage::StagePhysics& physics,
                                       const HysteresisCalibration& c) {
  stage::StagePhysics p = physics;
  p.force_per_volt_n_per_v *= c.gain_compensation;
  return p;
}

stage::StagePhysics varied_physics(const StageVariation& v, const HysteresisCalibration& c) {
  stage::StagePhysics physics =
      stage::with_variation(stage::kIdentifiedPhysics, v.resonance_scale, v.damping_scale);
  physics = stage::with_load(physics, v.load_g * 1e-3);
  return calibrated_physics(physics, c);
}

stage::StageCoefficients simulated_stage_coefficients(const std::string& preset,
                                                      const StageVariation& variation) {
  const HysteresisCalibration c =
      calibrate_hysteresis(hysteresis_preset(preset), stage::kIdentifiedPhysics);
  return stage::coefficients(varied_physics(variation, c));
}

PlantSetup homed_identified_stage(const BoucWenParameters& hysteresis, double sample_time_s,
                                  int sub_steps) {
  const HysteresisCalibration cal = calibrate_hysteresis(hysteresis, stage::kIdentifiedPhysics);
  PlantSetup setup;
  setup.matrices =
      discretize(calibrated_physics(stage::kIdentifiedPhysics, cal), sample_time_s, sub_steps);
  setup.hysteresis = hysteresis;
  setup.initial = rest_state(cal);
  setup.encoder.zero_offset_m = cal.zero_offset_m;
  return setup;
}

}  // namespace nanoservo::sim
