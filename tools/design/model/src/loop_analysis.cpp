#include "nanoservo/design/model/loop_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nanoservo/design/hinf/uncertainty_weight.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "nanoservo/design/model/stabilizer.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::design::model {

using lti::Complex;

namespace {

double to_db(double magnitude) {
  return 20.0 * std::log10(magnitude);
}

double s_plane_real(const Complex& z, double t) {
  return std::log(std::abs(z)) / t;
}

double max_real_part(const std::vector<Complex>& poles, double t) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const Complex& z : poles) {
    if (std::abs(z) < 1e-12) continue;  // pure delays
    worst = std::max(worst, s_plane_real(z, t));
  }
  return worst;
}

StateSpace unit_feedback(const Zpk& loop) {
  const StateSpace forward = cascade_state_space(loop);
  const StateSpace identity = lti::gain_system(Eigen::MatrixXd::Identity(1, 1), loop.sample_time);
  return lti::feedback(forward, identity, -1);
}

// Discrete Lyapunov P = A P Aᵀ + B Bᵀ by the Kronecker form (the systems here have < 40 states).
double h2_norm_squared(const StateSpace& s) {
  const Eigen::Index n = s.states();
  if (n == 0) return s.D.squaredNorm();
  const Eigen::MatrixXd kron_aa = [&] {
    Eigen::MatrixXd k(n * n, n * n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) k.block(i * n, j * n, n, n) = s.A(i, j) * s.A;
    }
    return k;
  }();
  const Eigen::MatrixXd bbt = s.B * s.B.transpose();
  const Eigen::VectorXd vec_q = Eigen::Map<const Eigen::VectorXd>(bbt.data(), n * n);
  const Eigen::VectorXd vec_p =
      (Eigen::MatrixXd::Identity(n * n, n * n) - kron_aa).partialPivLu().solve(vec_q);
  const Eigen::MatrixXd p = Eigen::Map<const Eigen::MatrixXd>(vec_p.data(), n, n);
  return (s.C * p * s.C.transpose() + s.D * s.D.transpose())(0, 0);
}

// |S| at the reference, its multiples and the fixed 100/150 Hz points.
void record_sensitivity_points(LoopFigures& f, const Zpk& loop, double omega0) {
  const auto s_of = [&](double w) { return std::abs(1.0 / (1.0 + frequency_response(loop, w))); };
  f.s_at_reference = s_of(omega0);
  f.s_at_2f = s_of(2.0 * omega0);
  f.s_at_3f = s_of(3.0 * omega0);
  f.s_at_100hz = s_of(2.0 * M_PI * 100.0);
  f.s_at_150hz = s_of(2.0 * M_PI * 150.0);
  for (int k = 1; k <= 10; ++k) {
    const double w = k * omega0;
    f.s_at_multiples.push_back(w < M_PI / loop.sample_time ? s_of(w) : 0.0);
  }
}

}  // namespace

std::vector<double> analysis_grid(double sample_time, int points) {
  const double nyquist = M_PI / sample_time;
  const double low = 2.0 * M_PI * 0.01;
  std::vector<double> grid(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    grid[static_cast<std::size_t>(i)] =
        low * std::pow(0.9999 * nyquist / low, static_cast<double>(i) / (points - 1));
  }
  return grid;
}

Zpk loop_transfer(const Zpk& k, const DiscreteDesign& design, const Zpk& true_plant) {
  Zpk plant_m =
      design.computation_delay ? multiply(delay(design.sample_time), true_plant) : true_plant;
  return multiply(multiply(k, design.internal_model), plant_m);
}

std::vector<Complex> closed_loop_poles(const Zpk& loop) {
  const lti::ComplexVector p = lti::poles(unit_feedback(loop));
  return {p.begin(), p.end()};
}

LoopFigures analyze_loop(const Zpk& loop, double omega0) {
  LoopFigures f;
  const double t = loop.sample_time;
  f.poles_z = closed_loop_poles(loop);
  for (const Complex& z : f.poles_z) f.max_pole_radius = std::max(f.max_pole_radius, std::abs(z));
  f.stable = f.max_pole_radius < 1.0;
  f.slowest_pole_real_rad_s = max_real_part(f.poles_z, t);
  f.slowest_time_constant_s = f.slowest_pole_real_rad_s < 0.0
                                  ? -1.0 / f.slowest_pole_real_rad_s
                                  : std::numeric_limits<double>::infinity();

  const std::vector<double> grid = analysis_grid(t);
  std::vector<Complex> l(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) l[i] = frequency_response(loop, grid[i]);
  bool below = false;
  f.gain_margin_db = std::numeric_limits<double>::infinity();
  f.phase_margin_deg = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const double s = std::abs(1.0 / (1.0 + l[i]));
    const double tm = std::abs(l[i] / (1.0 + l[i]));
    if (s > f.max_sensitivity) {
      f.max_sensitivity = s;
      f.max_sensitivity_hz = grid[i] / (2.0 * M_PI);
    }
    f.max_complementary = std::max(f.max_complementary, tm);
    if (!below && tm < std::sqrt(0.5)) {
      below = true;
      f.bandwidth_hz = grid[i] / (2.0 * M_PI);
    }
    if (i == 0) continue;
    // Crossovers, refined by bisection between grid points.
    const auto refine = [&](auto value_of) {
      double a = grid[i - 1];
      double b = grid[i];
      const double va = value_of(frequency_response(loop, a));
      for (int k = 0; k < 50; ++k) {
        const double m = std::sqrt(a * b);
        if ((value_of(frequency_response(loop, m)) > 0.0) == (va > 0.0)) {
          a = m;
        } else {
          b = m;
        }
      }
      return std::sqrt(a * b);
    };
    if ((std::abs(l[i - 1]) - 1.0) * (std::abs(l[i]) - 1.0) < 0.0) {
      const double w = refine([](Complex v) { return std::abs(v) - 1.0; });
      const double pm = 180.0 + std::arg(frequency_response(loop, w)) * 180.0 / M_PI;
      const double wrapped = pm > 180.0 ? pm - 360.0 : pm;
      if (std::abs(wrapped) < std::abs(f.phase_margin_deg)) {
        f.phase_margin_deg = wrapped;
        f.phase_margin_hz = w / (2.0 * M_PI);
      }
    }
    if (l[i - 1].imag() * l[i].imag() < 0.0 && (l[i - 1].real() < 0.0 || l[i].real() < 0.0)) {
      const double w = refine([](Complex v) { return v.imag(); });
      const Complex v = frequency_response(loop, w);
      if (v.real() < 0.0) {
        const double gm = -to_db(std::abs(v));
        if (std::abs(gm) < std::abs(f.gain_margin_db)) {
          f.gain_margin_db = gm;
          f.gain_margin_hz = w / (2.0 * M_PI);
        }
        if (gm < 0.0 && gm > f.lower_gain_margin_db) {
          f.lower_gain_margin_db = gm;
          f.lower_gain_margin_hz = w / (2.0 * M_PI);
        }
      }
    }
  }
  record_sensitivity_points(f, loop, omega0);
  return f;
}

NoiseFigures analyze_noise(const DesignSpec& spec, const Zpk& k, const DiscreteDesign& design) {
  NoiseFigures n;
  const Zpk c = multiply(k, design.internal_model);
  // u = −C/(1 + C G_m) n
  const StateSpace noise_to_u =
      lti::feedback(cascade_state_space(c), cascade_state_space(design.plant_measured), -1);
  const double h2 = std::sqrt(std::max(0.0, h2_norm_squared(noise_to_u)));
  const double q = spec.sensor.resolution_m;
  n.dac_rms_v_per_lsb = h2 * q / std::sqrt(12.0);
  n.dac_rms_v_total =
      h2 * std::sqrt(q * q / 12.0 + spec.sensor.noise_rms_m * spec.sensor.noise_rms_m);
  const double dac_lsb =
      (spec.actuator.sigma2_v - spec.actuator.sigma1_v) / std::ldexp(1.0, spec.actuator.dac_bits);
  n.dac_rms_in_dac_lsb = n.dac_rms_v_per_lsb / dac_lsb;
  const double nyquist = M_PI / design.sample_time;
  n.controller_gain_at_10khz_v_per_m =
      std::abs(frequency_response(c, std::min(2.0 * M_PI * 1.0e4, 0.999 * nyquist)));
  for (double w : analysis_grid(design.sample_time, 2000)) {
    if (w < 2.0 * M_PI * 2000.0) continue;
    n.controller_max_gain_above_2khz_v_per_m =
        std::max(n.controller_max_gain_above_2khz_v_per_m, std::abs(frequency_response(c, w)));
  }
  return n;
}

RobustnessFigures analyze_robustness(const DesignSpec& spec, const Zpk& k,
                                     const DiscreteDesign& design) {
  RobustnessFigures r;
  const RobustnessSpec& set = spec.robustness;
  const stage::StageCoefficients nominal{spec.plant.a2, spec.plant.a1, spec.plant.a0,
                                         spec.plant.b0};
  const stage::StagePhysics physics = stage::physics_from_coefficients(nominal);
  const double t = design.sample_time;
  const auto plant_zpk = [&](const stage::StageCoefficients& g) {
    return zoh_zpk(lti::TransferFunction::continuous_descending({g.b0}, {1.0, g.a2, g.a1, g.a0}),
                   t);
  };
  r.max_stable_load_kg = -1.0;
  const auto record_worst = [&](const std::vector<Complex>& poles) {
    for (const Complex& z : poles)
      r.grid_max_pole_radius = std::max(r.grid_max_pole_radius, std::abs(z));
    const double worst = max_real_part(poles, t);
    r.grid_max_real_rad_s = std::max(r.grid_max_real_rad_s, worst);
    return worst;
  };
  bool load_chain = true;
  for (int i = 0; i < set.load_points; ++i) {
    const double load = set.load_max_kg * i / (set.load_points - 1);
    const Zpk g = plant_zpk(stage::coefficients_with_load(load, physics));
    const double worst = record_worst(closed_loop_poles(loop_transfer(k, design, g)));
    r.loads_kg.push_back(load);
    r.load_max_real_rad_s.push_back(worst);
    if (load_chain && worst < 0.0) {
      r.max_stable_load_kg = load;
    } else {
      load_chain = false;
    }
  }
  std::vector<bool> stable_scale;
  for (int i = 0; i < set.resonance_points; ++i) {
    const double scale =
        set.resonance_scale_min +
        (set.resonance_scale_max - set.resonance_scale_min) * i / (set.resonance_points - 1);
    const Zpk g = plant_zpk(stage::coefficients_with_variation(scale, 1.0, physics));
    const double worst = record_worst(closed_loop_poles(loop_transfer(k, design, g)));
    r.scales.push_back(scale);
    r.scale_max_real_rad_s.push_back(worst);
    stable_scale.push_back(worst < 0.0);
  }
  // The stable interval that contains the grid point nearest to 1.
  std::size_t centre = 0;
  for (std::size_t i = 0; i < r.scales.size(); ++i) {
    if (std::abs(r.scales[i] - 1.0) < std::abs(r.scales[centre] - 1.0)) centre = i;
  }
  if (stable_scale[centre]) {
    std::size_t lo = centre;
    std::size_t hi = centre;
    while (lo > 0 && stable_scale[lo - 1]) --lo;
    while (hi + 1 < r.scales.size() && stable_scale[hi + 1]) ++hi;
    r.resonance_scale_min = r.scales[lo];
    r.resonance_scale_max = r.scales[hi];
  }
  r.certified = std::all_of(r.load_max_real_rad_s.begin(), r.load_max_real_rad_s.end(),
                            [](double v) { return v < 0.0; }) &&
                std::all_of(stable_scale.begin(), stable_scale.end(), [](bool v) { return v; });
  // Small gain (hinf/uncertainty_weight.hpp): sup_ω |T(e^{jωT})| · W_Δ(ω) < 1, W_Δ the
  // unfitted max over the densely sampled set of |G_r,d/G_d − 1| with the ZOH plants, on a
  // dense log grid from 1 Hz to 0.999·Nyquist.
  const hinf::StageUncertaintySet dense = uncertainty_set(set);
  r.small_gain_set_members = dense.load_points + dense.resonance_points;
  const std::vector<double> grid = hinf::envelope_grid(t, kSmallGainPoints);
  r.small_gain_points = static_cast<int>(grid.size());
  const hinf::ErrorEnvelope envelope = hinf::multiplicative_error_envelope(
      lti::TransferFunction::continuous_descending(
          {spec.plant.b0}, {1.0, spec.plant.a2, spec.plant.a1, spec.plant.a0}),
      dense, t, grid);
  const Zpk nominal_loop = loop_transfer(k, design, design.plant);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const Complex l = frequency_response(nominal_loop, grid[i]);
    const double tm = std::abs(l / (1.0 + l));
    r.small_gain_t.push_back(tm);
    r.small_gain_envelope.push_back(envelope.magnitude[i]);
    if (tm * envelope.magnitude[i] > r.small_gain_peak) {
      r.small_gain_peak = tm * envelope.magnitude[i];
      r.small_gain_peak_hz = grid[i] / (2.0 * M_PI);
      r.small_gain_t_at_peak = tm;
      r.small_gain_envelope_at_peak = envelope.magnitude[i];
    }
  }
  r.small_gain_certified = r.small_gain_peak < 1.0;
  return r;
}

}  // namespace nanoservo::design::model
