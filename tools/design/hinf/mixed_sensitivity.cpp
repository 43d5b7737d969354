#include "nanoservo/design/hinf/mixed_sensitivity.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "nanoservo/design/hinf/sweep.hpp"
#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"

namespace nanoservo::design::hinf {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;

void require_weight(const lti::TransferFunction& w, const char* name, bool strictly_proper) {
  if (w.is_discrete()) throw std::invalid_argument(std::string(name) + " must be continuous");
  if (!w.is_proper()) throw std::invalid_argument(std::string(name) + " must be proper");
  if (strictly_proper && !w.is_strictly_proper())
    throw std::invalid_argument(std::string(name) + " must be strictly proper (D11 = 0)");
  for (const auto& p : w.poles())
    if (!(p.real() < 0.0))
      throw std::invalid_argument(std::string(name) + " has a pole with Re ≥ 0 at " +
                                  std::to_string(p.real()) + (p.imag() >= 0 ? "+" : "") +
                                  std::to_string(p.imag()) + "j");
}

// Frequency range for norm sweeps: two decades around the weights' and the plant's dynamics.
std::pair<double, double> sweep_range(const MixedSensitivitySpec& spec) {
  double low = spec.reference_omega, high = spec.reference_omega;
  auto include = [&](const lti::TransferFunction& w) {
    for (const auto& p : w.poles()) {
      low = std::min(low, std::abs(p));
      high = std::max(high, std::abs(p));
    }
  };
  include(spec.w1);
  include(spec.w2);
  if (spec.w3) include(*spec.w3);
  if (spec.robust_stability_weight) include(*spec.robust_stability_weight);
  if (spec.harmonic_weight) include(*spec.harmonic_weight);
  return {std::max(low, 1e-6) / 100.0, std::max(high, 2.0 * M_PI * 2e4) * 100.0};
}

}  // namespace

lti::TransferFunction pade_delay(double tau, int order) {
  if (!(tau > 0.0) || order < 1)
    throw std::invalid_argument("Padé delay needs τ > 0 and order ≥ 1");
  // c_k = (2N − k)! N! / ((2N)! k! (N − k)!), numerator Σ (−τs)^k c_k, denominator Σ (τs)^k c_k.
  std::vector<double> num(static_cast<std::size_t>(order) + 1), den(num.size());
  double c = 1.0;
  double tk = 1.0;
  for (int k = 0; k <= order; ++k) {
    if (k > 0) {
      c *= static_cast<double>(order - k + 1) / (static_cast<double>(k) * (2.0 * order - k + 1));
      tk *= tau;
    }
    den[static_cast<std::size_t>(k)] = c * tk;
    num[static_cast<std::size_t>(k)] = (k % 2 == 0 ? 1.0 : -1.0) * c * tk;
  }
  return lti::TransferFunction(lti::Polynomial::from_ascending(num),
                               lti::Polynomial::from_ascending(den));
}

lti::TransferFunction augmented_plant(double b0, double omega0, double zeta) {
  return lti::TransferFunction(
      lti::Polynomial::constant(b0),
      lti::Polynomial::from_ascending({omega0 * omega0, 2.0 * zeta * omega0, 1.0}));
}

GeneralizedPlant build_mixed_sensitivity_plant(const MixedSensitivitySpec& spec) {
  if (!(spec.plant_gain > 0.0) || !std::isfinite(spec.plant_gain))
    throw std::invalid_argument("plant gain b0 must be positive and finite");
  if (!(spec.reference_omega > 0.0)) throw std::invalid_argument("reference ω0 must be positive");
  if (!(spec.synthesis_damping >= 0.0) || spec.synthesis_damping >= 1.0)
    throw std::invalid_argument("synthesis damping ζ must lie in [0, 1)");
  if (!(spec.input_disturbance_weight >= 0.0))
    throw std::invalid_argument("input disturbance weight ρ must be ≥ 0");
  if (!(spec.control_regularization >= 0.0))
    throw std::invalid_argument("control regularization ε must be ≥ 0");
  if (!(spec.loop_delay_s >= 0.0)) throw std::invalid_argument("loop delay must be ≥ 0");
  require_weight(spec.w1, "W1", true);
  require_weight(spec.w2, "W2", false);
  if (spec.w3) require_weight(*spec.w3, "W3", false);
  if (spec.robust_stability_weight) require_weight(*spec.robust_stability_weight, "W_Δ", false);
  if (spec.harmonic_weight) require_weight(*spec.harmonic_weight, "W_h", true);

  const StateSpace g = lti::to_state_space(
      augmented_plant(spec.plant_gain, spec.reference_omega, spec.synthesis_damping));
  StateSpace p;
  if (spec.loop_delay_s > 0.0) {
    p = lti::to_state_space(pade_delay(spec.loop_delay_s, spec.pade_order));
  } else {
    p.A = MatrixXd::Zero(0, 0);
    p.B = MatrixXd::Zero(0, 1);
    p.C = MatrixXd::Zero(1, 0);
    p.D = MatrixXd::Identity(1, 1);
  }
  const StateSpace w1 = lti::to_state_space(spec.w1);
  const StateSpace w2 = lti::to_state_space(spec.w2);
  StateSpace w3;
  if (spec.w3) w3 = lti::to_state_space(*spec.w3);
  const bool with_rs = spec.robust_stability_weight.has_value();
  StateSpace wr;
  if (with_rs) wr = lti::to_state_space(*spec.robust_stability_weight);
  const bool with_h = spec.harmonic_weight.has_value();
  StateSpace wh;
  if (with_h) wh = lti::to_state_space(*spec.harmonic_weight);

  const Index ng = g.states(), np = p.states(), n1 = w1.states(), n2 = w2.states();
  const Index n3 = spec.w3 ? w3.states() : 0;
  const Index nr = with_rs ? wr.states() : 0;
  const Index nh = with_h ? wh.states() : 0;
  const Index ig = 0, ip = ng, i1 = ip + np, i2 = i1 + n1, i3 = i2 + n2, ir = i3 + n3, ih = ir + nr,
              n = ih + nh;
  const bool with_d = spec.input_disturbance_weight > 0.0;
  const bool with_eps = spec.control_regularization > 0.0;
  const Index nw = with_d ? 2 : 1;
  const Index nz =
      2 + (spec.w3 ? 1 : 0) + (with_eps ? 1 : 0) + (with_rs ? 1 : 0) + (with_h ? 1 : 0);
  const Index iu = nw;  // column of u
  const Index iy = nz;  // row of y
  const double rho = spec.input_disturbance_weight;

  GeneralizedPlant out;
  out.disturbances = nw;
  out.performances = nz;
  StateSpace& P = out.system;
  P.A = MatrixXd::Zero(n, n);
  P.B = MatrixXd::Zero(n, nw + 1);
  P.C = MatrixXd::Zero(nz + 1, n);
  P.D = MatrixXd::Zero(nz + 1, nw + 1);

  // Plant G_A,ζ driven by the delayed control plus ρ d.
  P.A.block(ig, ig, ng, ng) = g.A;
  P.A.block(ig, ip, ng, np) = g.B * p.C;
  P.B.block(ig, iu, ng, 1) = g.B * p.D;
  if (with_d) P.B.block(ig, 1, ng, 1) = rho * g.B;
  // Padé delay.
  P.A.block(ip, ip, np, np) = p.A;
  P.B.block(ip, iu, np, 1) = p.B;
  // W1 on e = r − y_p.
  P.A.block(i1, i1, n1, n1) = w1.A;
  P.A.block(i1, ig, n1, ng) = -w1.B * g.C;
  P.B.block(i1, 0, n1, 1) = w1.B;
  P.C.block(0, i1, 1, n1) = w1.C;
  // W2 on y_p.
  P.A.block(i2, i2, n2, n2) = w2.A;
  P.A.block(i2, ig, n2, ng) = w2.B * g.C;
  P.C.block(1, i2, 1, n2) = w2.C;
  P.C.block(1, ig, 1, ng) = w2.D * g.C;
  Index row = 2;
  if (spec.w3) {
    P.A.block(i3, i3, n3, n3) = w3.A;
    P.B.block(i3, iu, n3, 1) = w3.B;
    P.C.block(row, i3, 1, n3) = w3.C;
    P.D(row, iu) = w3.D(0, 0);
    ++row;
  }
  if (with_eps) {
    P.D(row, iu) = spec.control_regularization;
    ++row;
  }
  // W_Δ on y_p (robust mode).
  if (with_rs) {
    P.A.block(ir, ir, nr, nr) = wr.A;
    P.A.block(ir, ig, nr, ng) = wr.B * g.C;
    P.C.block(row, ir, 1, nr) = wr.C;
    P.C.block(row, ig, 1, ng) = wr.D * g.C;
    ++row;
  }
  // W_h on e = r − y_p (strictly proper: D11 stays 0).
  if (with_h) {
    P.A.block(ih, ih, nh, nh) = wh.A;
    P.A.block(ih, ig, nh, ng) = -wh.B * g.C;
    P.B.block(ih, 0, nh, 1) = wh.B;
    P.C.block(row, ih, 1, nh) = wh.C;
  }
  // Measurement y = e.
  P.C.block(iy, ig, 1, ng) = -g.C;
  P.D(iy, 0) = 1.0;
  return out;
}

double mixed_sensitivity_norm_sweep(const MixedSensitivitySpec& spec, const StateSpace& K) {
  MixedSensitivitySpec nominal = spec;
  nominal.synthesis_damping = 0.0;
  nominal.loop_delay_s = 0.0;
  nominal.input_disturbance_weight = 0.0;
  nominal.control_regularization = 0.0;
  const GeneralizedPlant P = build_mixed_sensitivity_plant(nominal);
  const StateSpace cl = close_loop(P, K);
  const auto [low, high] = sweep_range(spec);
  return sweep_peak_gain(cl, low, high, 4000).peak_gain;
}

StabilizerDesign synthesize_stabilizer(const MixedSensitivitySpec& spec) {
  StabilizerDesign out;
  out.method =
      "H∞ mixed sensitivity, γ-iteration (bisection) with Glover–Doyle two-Riccati "
      "central controller; ARE by balanced Hamiltonian ordered complex Schur + Newton";
  try {
    out.plant = build_mixed_sensitivity_plant(spec);
  } catch (const std::invalid_argument& e) {
    out.reason = e.what();
    return out;
  }
  const GammaIteration it = iterate_gamma(out.plant, spec.gamma_options);
  out.riccati_pairs_solved = it.riccati_pairs_solved;
  if (!it.ok) {
    out.reason = it.reason;
    return out;
  }
  out.gamma_opt = it.gamma_feasible;
  out.gamma_opt_lower = it.gamma_infeasible;
  // Feasibility near γ_opt is decided by rounding-level sign tests, so the bisection's verdict
  // can flip just above it; step γ up by 2% at a time (at most 10 steps) until the central
  // controller is built and stabilizes the synthesis loop.
  CentralController k;
  out.gamma = spec.fixed_gamma > 0.0 ? spec.fixed_gamma : spec.gamma_factor * it.gamma_feasible;
  for (int attempt = 0;; ++attempt) {
    k = central_controller(out.plant, out.gamma, spec.gamma_options.semidefinite_tolerance);
    if (k.ok && lti::is_stable(close_loop(out.plant, k.controller))) break;
    if (spec.fixed_gamma > 0.0 || attempt == 10) {
      out.reason = "central controller at γ = " + std::to_string(out.gamma) + ": " +
                   (k.ok ? std::string("synthesis closed loop is not stable") : k.reason);
      return out;
    }
    out.gamma *= 1.02;
  }
  out.controller_continuous = k.controller;
  const StateSpace cl = close_loop(out.plant, k.controller);
  if (!lti::is_stable(cl)) {
    out.reason =
        "synthesis closed loop is not stable (numerical failure of the central controller)";
    return out;
  }
  const auto [low, high] = sweep_range(spec);
  out.achieved_norm_sweep = sweep_peak_gain(cl, low, high, 4000).peak_gain;
  out.original_norm_sweep = mixed_sensitivity_norm_sweep(spec, k.controller);
  out.ok = true;
  return out;
}

}  // namespace nanoservo::design::hinf
