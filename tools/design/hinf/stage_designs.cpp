#include "nanoservo/design/hinf/stage_designs.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::design::hinf {
namespace {

constexpr double kPi = std::numbers::pi;

lti::TransferFunction plant_of(const stage::StageCoefficients& c) {
  return third_order_plant(c.a2, c.a1, c.a0, c.b0);
}

// The identified split, rescaled so that the given nominal plant is the unloaded stage.
stage::StagePhysics physics_of(const lti::TransferFunction& nominal) {
  const auto n = nominal.normalized();
  const stage::StageCoefficients c{n.denominator().coefficient(2), n.denominator().coefficient(1),
                                   n.denominator().coefficient(0), n.numerator().coefficient(0)};
  return stage::physics_from_coefficients(c);
}

bool stable_with(const StateSpace& kd, const lti::TransferFunction& nominal,
                 const lti::TransferFunction& actual, double omega0) {
  return evaluate_discrete_loop(kd, nominal, actual, omega0, {.frequency_figures = false}).stable;
}

}  // namespace

lti::TransferFunction resonance_uncertainty_term(double g0, double hz, double zeta) {
  const double wp = 2.0 * kPi * hz;
  return lti::TransferFunction::continuous_descending({g0, 0.0, 0.0},
                                                      {1.0, 2.0 * zeta * wp, wp * wp});
}

MixedSensitivitySpec stage_spec(const lti::TransferFunction& plant, double omega0, double T,
                                const lti::TransferFunction& w1, const lti::TransferFunction& w2,
                                const StageDesignSettings& settings) {
  MixedSensitivitySpec s;
  s.plant_gain = plant.normalized().numerator().coefficient(0);
  s.reference_omega = omega0;
  s.synthesis_damping = settings.zeta;
  s.w1 = w1;
  s.w2 = settings.mode == StageDesignSettings::Mode::kResonanceTerm
             ? w2 + resonance_uncertainty_term(settings.robust_g0, settings.robust_hz,
                                               settings.robust_zeta)
             : w2;
  if (settings.w3 > 0.0) s.w3 = lti::TransferFunction::constant(settings.w3);
  if (settings.harmonic_gain > 0.0) {
    lti::TransferFunction wh = lti::TransferFunction::constant(0.0);
    // Mixed sensitivity places closed-loop poles at the weight's lightly damped poles (as it
    // does at the internal model's; tools/design/README.md, "Harmonic weight"), so each harmonic
    // term decays at least 1.25× faster than the slowest mode allowed. Where that needs ζh > 0.5
    // the term is no longer selective (low references: the harmonics sit where W1 already keeps S
    // small) and is left out rather than turned into a broadband weight.
    const double min_decay_rad_s = 1.25 / settings.max_time_constant_s;
    bool any = false;
    for (const int k : {2, 3}) {
      const double wk = k * omega0;
      const double decay = std::max(settings.harmonic_zeta * wk, min_decay_rad_s);
      if (decay > 0.5 * wk) continue;
      const double gk = settings.harmonic_gain * std::abs(w1.frequency_response(wk));
      const double c = 2.0 * decay;
      wh = wh + lti::TransferFunction::continuous_descending({gk * c, 0.0}, {1.0, c, wk * wk});
      any = true;
    }
    if (any) s.harmonic_weight = wh;
  }
  s.input_disturbance_weight = settings.rho;
  s.control_regularization = settings.epsilon;
  s.loop_delay_s = match_augmented_plant(plant, omega0, T).delay_s;
  s.pade_order = settings.pade_order;
  s.gamma_factor = settings.gamma_factor;
  return s;
}

namespace {

StageDesign design_at_rho(const lti::TransferFunction& plant, double omega0, double T,
                          const lti::TransferFunction& w1, const lti::TransferFunction& w2,
                          const StageDesignSettings& settings) {
  StageDesign out;
  out.match = match_augmented_plant(plant, omega0, T);
  DiscretizationSettings ds;
  ds.sample_time = T;
  ds.gain_ratio = out.match.gain_ratio;
  const MixedSensitivitySpec base = stage_spec(plant, omega0, T, w1, w2, settings);
  out.synthesis = synthesize_stabilizer(base);
  if (!out.synthesis.ok) return out;
  if (settings.mode == StageDesignSettings::Mode::kRobust) {
    if (!(settings.robust_margin > 0.0) || settings.robust_max_iterations < 1) {
      out.synthesis.ok = false;
      out.synthesis.reason = "robust mode needs robust_margin > 0 and at least one iteration";
      return out;
    }
    RobustWeighting rw;
    rw.paper_mode = out.synthesis;
    rw.paper_mode_discrete =
        discretize_stabilizer(out.synthesis.controller_continuous, plant, omega0, ds);
    rw.envelope = multiplicative_error_envelope(plant, settings.uncertainty, T, envelope_grid(T));
    rw.fit = fit_uncertainty_weight(rw.envelope, settings.robust_fit_sections);
    // The fixed point c = (1 + m)·γ(c), with γ(c) = γ_factor·γ_opt(c) as in every other design.
    // γ_opt(c)/c is the optimum of the problem whose performance channels are scaled by 1/c
    // against an unscaled W_Δ,fit channel, so it does not increase with c: the c that satisfy
    // γ_factor·γ_opt(c) ≤ c/(1 + m) form a half line [c*, ∞), and c* is the least robust
    // (best performing) design whose synthesis enforces ‖W_Δ,fit T‖∞ ≤ γ/c = 1/(1 + m). It
    // exists exactly when T can be pushed below 1/((1 + m)·W_Δ,fit) at all. c* is found by
    // bisection in log c on one Riccati pair per step (feasibility at γ = c/((1 + m)γ_factor)),
    // starting from the paper-weight design's c = (1 + m)·γ; the central controller is then
    // built at γ = c/(1 + m).
    const double factor = 1.0 + settings.robust_margin;
    MixedSensitivitySpec spec = base;
    spec.gamma_options.semidefinite_tolerance = kResolvedSemidefiniteTolerance;
    const auto plant_at = [&](double c) {
      spec.robust_stability_weight = c * rw.fit.weight;
      return build_mixed_sensitivity_plant(spec);
    };
    const auto feasible = [&](double c) {
      const bool ok = test_gamma(plant_at(c), c / (factor * settings.gamma_factor),
                                 kResolvedSemidefiniteTolerance)
                          .feasible;
      rw.iterations.push_back({c, ok ? c / factor : 0.0});
      return ok;
    };
    double lo = factor * out.synthesis.gamma;
    double hi = lo;
    if (!feasible(lo)) {
      lo = 0.0;
      for (int k = 0;; ++k) {
        if (k == settings.robust_max_iterations) {
          out.synthesis.ok = false;
          out.synthesis.reason =
              "robust mode: no scale c up to " + std::to_string(hi) +
              " makes c·W_Δ achievable with ‖W_Δ T‖∞ < 1/(1 + margin): the uncertainty set "
              "is too large for robust stability with this delay and these weights";
          out.robust = rw;
          return out;
        }
        lo = hi;
        hi *= 2.0;
        if (feasible(hi)) break;
      }
      while (hi / lo - 1.0 > 2e-3) {
        const double mid = std::sqrt(lo * hi);
        (feasible(mid) ? hi : lo) = mid;
      }
    }
    // The central controller near the boundary can fail to stabilize the synthesis loop by
    // rounding (synthesize_stabilizer's own rule); step c up by 1 % at a time.
    for (int attempt = 0;; ++attempt) {
      spec.robust_stability_weight = hi * rw.fit.weight;
      spec.fixed_gamma = hi / factor;
      spec.gamma_options.initial_gamma = hi / factor;
      StabilizerDesign d = synthesize_stabilizer(spec);
      if (d.ok) {
        out.synthesis = d;
        break;
      }
      if (attempt == 5) {
        out.synthesis = d;
        out.synthesis.reason = "robust mode, c = " + std::to_string(hi) + ": " + d.reason;
        out.robust = rw;
        return out;
      }
      hi *= 1.01;
    }
    rw.scale = hi;
    rw.synthesis_bound = out.synthesis.gamma / hi;
    out.robust = rw;
  }
  out.discrete = discretize_stabilizer(out.synthesis.controller_continuous, plant, omega0, ds);
  out.nominal = evaluate_discrete_loop(out.discrete.controller, plant, plant, omega0);
  if (!out.nominal.stable) {
    out.synthesis.ok = false;
    out.synthesis.reason = "the discretized stabilizer does not stabilize the 20 kHz loop";
  }
  return out;
}

}  // namespace

StageDesign design_stage_stabilizer(const lti::TransferFunction& plant, double omega0, double T,
                                    const lti::TransferFunction& w1,
                                    const lti::TransferFunction& w2,
                                    const StageDesignSettings& settings) {
  // ρ is what damps the internal-model pair (tools/design/README.md, "Synthesis"); the damping it
  // buys falls with ω0 (W1 ∝ 1/ω² weighs the disturbance response at ω0 less): ρ = 0.1 gives −159
  // rad/s at 5 Hz, −79 at 50 Hz and −20 at 200 Hz, and ρ = 0.4 gives −81 at 200 Hz. So when the
  // slowest mode misses the time-constant bound, ρ is doubled (up to max_rho_doublings times) and
  // the whole design repeated; a design that meets the bound at the stated ρ is never touched.
  StageDesignSettings s = settings;
  StageDesign out;
  for (int k = 0;; ++k) {
    out = design_at_rho(plant, omega0, T, w1, w2, s);
    out.rho_used = s.rho;
    out.rho_doublings = k;
    if (!out.synthesis.ok || !(s.rho > 0.0) || k == settings.max_rho_doublings ||
        out.nominal.slowest_time_constant_s <= settings.max_time_constant_s)
      return out;
    s.rho *= 2.0;
  }
}

SmallGainBound discrete_small_gain_bound(const StateSpace& kd, const lti::TransferFunction& nominal,
                                         double omega0, const StageUncertaintySet& set,
                                         int points) {
  const double T = kd.sample_time;
  const std::vector<double> grid = envelope_grid(T, points);
  const ErrorEnvelope env = multiplicative_error_envelope(nominal, set, T, grid);
  const lti::TransferFunction gd = lti::c2d_zoh(nominal, T).normalized();
  const lti::Polynomial lambda_d =
      lti::Polynomial::from_ascending({1.0, -2.0 * std::cos(omega0 * T), 1.0});
  SmallGainBound b;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const std::complex<double> z = std::exp(std::complex<double>(0.0, grid[i] * T));
    const std::complex<double> zinv = 1.0 / z;
    const std::complex<double> loop = lti::evaluate(kd, z)(0, 0) * gd.denominator().evaluate(zinv) /
                                      lambda_d.evaluate(zinv) * gd.evaluate(z) * zinv;
    const double t = std::abs(loop / (1.0 + loop));
    if (t * env.magnitude[i] > b.peak) {
      b.peak = t * env.magnitude[i];
      b.peak_hz = grid[i] / (2.0 * kPi);
      b.t_at_peak = t;
      b.envelope_at_peak = env.magnitude[i];
    }
  }
  return b;
}

RobustnessReport check_robustness(const StateSpace& kd, const lti::TransferFunction& nominal,
                                  double omega0) {
  RobustnessReport r;
  const stage::StagePhysics base = physics_of(nominal);
  r.max_stable_load_kg = -1.0;
  for (int grams = 0; grams <= 400; grams += 5) {
    const double kg = 1e-3 * grams;
    if (!stable_with(kd, nominal, plant_of(stage::coefficients_with_load(kg, base)), omega0)) break;
    r.max_stable_load_kg = kg;
  }
  r.loads_0_to_200g_stable = r.max_stable_load_kg >= 0.2 - 1e-12;
  for (int k = 1; k <= 50; ++k) {
    const double scale = 1.0 - 0.01 * k;
    if (!stable_with(kd, nominal, plant_of(stage::coefficients_with_variation(scale, 1.0, base)),
                     omega0))
      break;
    r.min_stable_resonance_scale = scale;
  }
  for (int k = 1; k <= 60; ++k) {
    const double scale = 1.0 + 0.01 * k;
    if (!stable_with(kd, nominal, plant_of(stage::coefficients_with_variation(scale, 1.0, base)),
                     omega0))
      break;
    r.max_stable_resonance_scale = scale;
  }

  // Small-gain envelope in discrete time.
  const double T = kd.sample_time;
  std::vector<lti::TransferFunction> set;
  for (int grams = 10; grams <= 200; grams += 10)
    set.push_back(lti::c2d_zoh(plant_of(stage::coefficients_with_load(1e-3 * grams, base)), T));
  for (int k = -10; k <= 10; ++k)
    if (k != 0)
      set.push_back(
          lti::c2d_zoh(plant_of(stage::coefficients_with_variation(1.0 + 0.02 * k, 1.0, base)), T));
  const lti::TransferFunction gd = lti::c2d_zoh(nominal, T);
  // Nominal T_d = L/(1+L), L = K_d · A_d/Λ_d · z⁻¹ · G_d, as in evaluate_discrete_loop.
  const lti::TransferFunction lambda_d(
      lti::Polynomial::from_ascending({1.0, -2.0 * std::cos(omega0 * T), 1.0}),
      lti::Polynomial::constant(1.0), T);
  const lti::TransferFunction gdn = gd.normalized();
  for (const double w : lti::log_space(1.0, kPi / T, 3000)) {
    const std::complex<double> z = std::exp(std::complex<double>(0.0, w * T));
    const std::complex<double> kz = lti::evaluate(kd, z)(0, 0);
    const std::complex<double> im =
        gdn.denominator().evaluate(1.0 / z) / lambda_d.numerator().evaluate(1.0 / z);
    const std::complex<double> g = gd.evaluate(z);
    const std::complex<double> loop = kz * im * g / z;
    const double t = std::abs(loop / (1.0 + loop));
    double delta = 0.0;
    for (const auto& p : set) delta = std::max(delta, std::abs(p.evaluate(z) / g - 1.0));
    if (t * delta > r.small_gain_bound) {
      r.small_gain_bound = t * delta;
      r.small_gain_frequency_hz = w / (2.0 * kPi);
    }
  }
  return r;
}

}  // namespace nanoservo::design::hinf
