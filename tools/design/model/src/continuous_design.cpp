#include "nanoservo/design/model/continuous_design.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "nanoservo/design/model/harmonic_modes.hpp"

namespace nanoservo::design::model {

using lti::Complex;
using lti::Polynomial;
using lti::TransferFunction;

ContinuousDesign make_continuous_design(const DesignSpec& spec) {
  ContinuousDesign d;
  d.omega0_rad_s = 2.0 * M_PI * spec.reference.frequency_hz;
  d.plant_a = Polynomial::from_descending({1.0, spec.plant.a2, spec.plant.a1, spec.plant.a0});
  d.plant_b = Polynomial::constant(spec.plant.b0);
  d.harmonics = spec.reference.harmonics;
  d.lambda = lambda_polynomial(harmonic_omegas(spec.reference));
  d.plant = TransferFunction(d.plant_b, d.plant_a);
  d.f1 = TransferFunction(-1.0 * d.plant_b, d.plant_a);
  d.f2_polynomial = (d.lambda - d.plant_a) / spec.plant.b0;
  // F = F1·F2 formed as polynomials: (−B)(Λ − A)/(B·A) = (A − Λ)/A after the constant B cancels.
  d.f = TransferFunction(-1.0 * (d.f2_polynomial * spec.plant.b0), d.plant_a);
  d.one_minus_f_inverse = TransferFunction(d.plant_a, d.lambda);
  d.augmented = TransferFunction(d.plant_b, d.lambda);
  return d;
}

double lemma1_residual(const ContinuousDesign& d) {
  double worst = 0.0;
  for (double w : {1.0, 10.0, 100.0, 1000.0, 1.0e4, 1.0e5}) {
    const Complex s(0.0, w);
    const Complex one_minus_f = 1.0 - d.f1.evaluate(s) * d.f2_polynomial.evaluate(s);
    const Complex target = d.lambda.evaluate(s) / d.plant_a.evaluate(s);
    worst = std::max(worst, std::abs(one_minus_f - target) / std::abs(target));
  }
  return worst;
}

PrintedKCheck check_printed_k(const DesignSpec& spec, const ContinuousDesign& d) {
  PrintedKCheck check;
  if (!spec.printed_k) return check;
  check.present = true;
  const Polynomial k_num = Polynomial::from_descending(spec.printed_k->numerator);
  const Polynomial k_den = Polynomial::from_descending(spec.printed_k->denominator);
  // 1 + G_A K = 0  ⇔  Λ·K_den + B·K_num = 0.
  const Polynomial characteristic = d.lambda * k_den + d.plant_b * k_num;
  check.closed_loop_poles = characteristic.roots();
  std::sort(check.closed_loop_poles.begin(), check.closed_loop_poles.end(),
            [](const Complex& a, const Complex& b) {
              return a.real() != b.real() ? a.real() > b.real() : a.imag() > b.imag();
            });
  check.max_real_part_rad_s = check.closed_loop_poles.front().real();
  check.stable = check.max_real_part_rad_s < 0.0;
  check.k_zeros = k_num.roots();
  return check;
}

TransferFunction paper_shape_stabilizer(const PrintedStabilizer& printed, double real_part) {
  const TransferFunction k =
      TransferFunction::continuous_descending(printed.numerator, printed.denominator);
  lti::ZeroPoleGain zpk = lti::to_zero_pole_gain(k);
  int mirrored = 0;
  for (Complex& z : zpk.zeros) {
    if (z.real() > 0.0) {
      z = Complex(real_part, z.imag());
      ++mirrored;
    }
  }
  if (mirrored == 0) throw std::invalid_argument("printed K has no right-half-plane zero");
  // The zpk gain (the leading coefficient) is kept: only the zero pair moves.
  return lti::from_zero_pole_gain(zpk);
}

}  // namespace nanoservo::design::model
