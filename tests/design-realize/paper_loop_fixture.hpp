#pragma once
// A complete discrete loop for the realize tests, built from the paper's data without the model
// pipeline: the identified plant (33) under ZOH, the internal model at f0 (exact on the unit
// circle), the paper-shape stabilizer (tools/design/README.md, "Paper-shape stand-in"; printed K
// with its right-half-plane zero pair moved to −50 ± j314.8 rad/s) by prewarped Tustin, θ̃1 (37)
// with α = 1/(200π), β = 1/(400π), γ = 3.78 under ZOH, θ1 = θ̃1 Λ_d/A_d and θ2 = G_m (1 + θ̃1) in z
// (tools/design/README.md, "Discrete realization").
#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/polynomial.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"

namespace nanoservo::design::realize::testing {

using C = std::complex<double>;

inline std::vector<C> tustin_roots(const std::vector<C>& s_roots, double c) {
  std::vector<C> z;
  for (C r : s_roots) z.push_back((c + r) / (c - r));
  return z;
}

// Continuous zpk k Π(s − z)/Π(s − p) -> discrete zpk by Tustin with scale c.
inline lti::ZeroPoleGain tustin(const std::vector<C>& zeros, const std::vector<C>& poles, double k,
                                double c, double t) {
  lti::ZeroPoleGain d;
  d.sample_time = t;
  d.zeros = tustin_roots(zeros, c);
  d.poles = tustin_roots(poles, c);
  for (std::size_t i = zeros.size(); i < poles.size(); ++i) d.zeros.push_back(C(-1.0, 0.0));
  C gain(k, 0.0);
  for (C zr : zeros) gain *= (c - zr);
  for (C p : poles) gain /= (c - p);
  d.gain = gain.real();
  return d;
}

inline lti::ZeroPoleGain zoh(const lti::TransferFunction& h, double t) {
  const lti::TransferFunction d = lti::c2d_zoh(h, t);
  lti::ZeroPoleGain z = lti::to_zero_pole_gain(d);
  // Poles mapped exactly from the continuous ones (c2d_zoh does; to_zero_pole_gain would
  // recompute them from the z-polynomial, so take them again from exp(pT)).
  z.poles.clear();
  for (C p : h.poles()) z.poles.push_back(std::exp(p * t));
  z.sample_time = t;
  return z;
}

inline lti::ZeroPoleGain multiply(lti::ZeroPoleGain a, const lti::ZeroPoleGain& b) {
  a.zeros.insert(a.zeros.end(), b.zeros.begin(), b.zeros.end());
  a.poles.insert(a.poles.end(), b.poles.begin(), b.poles.end());
  a.gain *= b.gain;
  return a;
}

struct PaperLoop {
  RealizationInput input;
};

// monic_internal_model: the internal-model unit is A_d(z^-1)/Λ_d(z^-1) with monic polynomials
// (model's convention, discrete_design.hpp) and K carries the gain A(0)Λ_d(1)/(Λ(0)A_d(1)) ≈ 1/T
// that maps the continuous G_A = b0/Λ to the discrete one; otherwise the internal model carries it.
inline PaperLoop paper_loop(double f0_hz, double fs_hz, double sigma2_v = 10.0,
                            bool monic_internal_model = true) {
  const double t = 1.0 / fs_hz;
  const double w0 = 2.0 * std::numbers::pi * f0_hz;
  PaperLoop loop;
  RealizationInput& in = loop.input;
  in.sample_rate_hz = fs_hz;
  in.internal_model_frequency_hz = f0_hz;
  in.reference_frequency_hz = f0_hz;
  in.sigma1_v = 0.0;
  in.sigma2_v = sigma2_v;
  in.computation_delay_samples = 1;
  in.design_name = "paper_loop_test";
  in.source_name = "paper-test.toml";
  in.source_hash = 0x0123456789abcdefULL;

  // Plant (33) and its ZOH.
  const lti::TransferFunction g =
      lti::TransferFunction::continuous_descending({5.13e5}, {1.0, 5810.0, 1.09e7, 3.52e10});
  const lti::ZeroPoleGain gd = zoh(g, t);
  in.plant = lti::to_state_space(lti::c2d_zoh(g, t));
  lti::ZeroPoleGain delay;
  delay.sample_time = t;
  delay.gain = 1.0;
  delay.poles = {C(0.0, 0.0)};
  const lti::ZeroPoleGain gm = multiply(gd, delay);

  // Internal model A_d/Λ_d in z^-1: zeros = plant poles, poles = e^{±jω0T} and z = 0.
  // Gain: G_d·IM must match G_A = b0/Λ (for which K was designed) at DC, so
  // IM(1) = A(0)/Λ(0); a monic A_d(z^-1)/Λ_d(z^-1) is smaller by about 1/T.
  lti::ZeroPoleGain im;
  im.sample_time = t;
  C a_d_at_1(1.0, 0.0);
  for (C p : gd.poles) a_d_at_1 *= (1.0 - p);
  const double lambda_d_at_1 = 4.0 * std::sin(0.5 * w0 * t) * std::sin(0.5 * w0 * t);
  im.gain = 3.52e10 / (w0 * w0) * lambda_d_at_1 / a_d_at_1.real();
  im.zeros = gd.poles;
  im.poles = {std::polar(1.0, w0 * t), std::polar(1.0, -w0 * t), C(0.0, 0.0)};

  // Paper-shape K. Printed K in s, then the RHP zero pair mirrored to −50.
  const lti::Polynomial knum =
      lti::Polynomial::from_descending({2.47e7, 5.04e10, 1.31e15, 1.70e18, 1.29e20, 1.68e23});
  const lti::Polynomial kden =
      lti::Polynomial::from_descending({1.0, 1.19e5, 7.15e9, 5.07e13, 2.45e17, 4.90e15, 2.45e13});
  std::vector<C> kz = knum.roots();
  std::vector<C> kp = kden.roots();
  for (C& z : kz) {
    if (z.real() > 0.0) z = C(-50.0, z.imag() > 0 ? 314.8 : -314.8);
  }
  // The printed double pole at ≈ −0.01 (W1) comes out of the root finder only to ~1e-8
  // relative; that is the designed model here (the test checks the realization, not K).
  const double c = w0 / std::tan(0.5 * w0 * t);
  in.blocks.k = tustin(kz, kp, knum.leading_coefficient() / kden.leading_coefficient(), c, t);

  // θ̃1 = γ / ((1 + α s)(1 + β s)).
  const double alpha = 1.0 / (200.0 * std::numbers::pi);
  const double beta = 1.0 / (400.0 * std::numbers::pi);
  const double gamma = 3.78;
  const lti::TransferFunction theta1_tilde_c = lti::TransferFunction::continuous_descending(
      {gamma / (alpha * beta)}, {1.0, 1.0 / alpha + 1.0 / beta, 1.0 / (alpha * beta)});
  const lti::ZeroPoleGain tt = zoh(theta1_tilde_c, t);
  // θ1 = θ̃1_d Λ_d(z^-1)/A_d(z^-1) = θ̃1_d · z Λ_d(z)/A_d(z): zeros e^{±jω0T} and 0, poles A_d.
  lti::ZeroPoleGain lambda_over_a;
  lambda_over_a.sample_time = t;
  lambda_over_a.gain = 1.0 / im.gain;
  lambda_over_a.zeros = {std::polar(1.0, w0 * t), std::polar(1.0, -w0 * t), C(0.0, 0.0)};
  lambda_over_a.poles = gd.poles;
  in.blocks.theta1 = multiply(tt, lambda_over_a);
  // 1 + θ̃1_d = (D + N)/D: zeros are the roots of D(z) + N(z).
  lti::Polynomial d_poly = lti::Polynomial::from_roots(tt.poles);
  lti::Polynomial n_poly = lti::Polynomial::from_roots(tt.zeros, tt.gain);
  lti::ZeroPoleGain one_plus;
  one_plus.sample_time = t;
  one_plus.gain = 1.0;
  one_plus.poles = tt.poles;
  one_plus.zeros = (d_poly + n_poly).roots();
  in.blocks.theta2 = multiply(gm, one_plus);
  in.blocks.theta2_wp = gm;
  if (monic_internal_model) {
    in.blocks.k.gain *= im.gain;
    in.blocks.theta1.gain *= im.gain;
    im.gain = 1.0;
  }
  in.blocks.internal_model = im;
  return loop;
}

}  // namespace nanoservo::design::realize::testing
