#include "nanoservo/design/model/discrete_design.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

#include "nanoservo/design/lti/balancing.hpp"
#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "nanoservo/design/model/harmonic_modes.hpp"

namespace nanoservo::design::model {

using lti::Complex;
using lti::ComplexVector;
using lti::Polynomial;
using lti::TransferFunction;

namespace {

// A root counts as real when its imaginary part is below this fraction of its magnitude.
constexpr double kRealTolerance = 1e-12;

bool is_real(const Complex& r) {
  return std::abs(r.imag()) <= kRealTolerance * std::abs(r);
}

// Conjugate pairs exact, real roots exactly real.
ComplexVector cleaned(const ComplexVector& roots) {
  const lti::RealAndPairedRoots split = lti::split_conjugate_pairs(roots);
  ComplexVector out;
  for (double r : split.real) out.emplace_back(r, 0.0);
  for (const Complex& c : split.upper) {
    out.push_back(c);
    out.push_back(std::conj(c));
  }
  return out;
}

void remove_one(ComplexVector& roots, const Complex& value) {
  const auto it = std::find(roots.begin(), roots.end(), value);
  if (it == roots.end()) throw std::logic_error("remove_one: root not present");
  roots.erase(it);
}

Zpk times_z(Zpk h) {
  const auto at_origin = std::find(h.poles.begin(), h.poles.end(), Complex(0.0, 0.0));
  if (at_origin != h.poles.end()) {
    h.poles.erase(at_origin);
  } else {
    h.zeros.emplace_back(0.0, 0.0);
  }
  return h;
}

// One real section of the cascade: poles (one real, two real or a conjugate pair) and
// numerator N(z) = Σ n_k z^k of degree ≤ the number of poles.
StateSpace section_state_space(const ComplexVector& poles, const std::vector<double>& n_ascending,
                               double sample_time) {
  const auto n = [&](std::size_t k) { return k < n_ascending.size() ? n_ascending[k] : 0.0; };
  StateSpace s;
  s.sample_time = sample_time;
  if (poles.size() == 1) {
    // (N1 z + N0)/(z − p) = N1 + (N0 + N1 p)/(z − p)
    const double p = poles[0].real();
    s.A = Eigen::MatrixXd::Constant(1, 1, p);
    s.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
    s.C = Eigen::MatrixXd::Constant(1, 1, n(0) + n(1) * p);
    s.D = Eigen::MatrixXd::Constant(1, 1, n(1));
    return s;
  }
  s.A.resize(2, 2);
  s.B.resize(2, 1);
  s.C.resize(1, 2);
  s.D = Eigen::MatrixXd::Constant(1, 1, n(2));
  if (is_real(poles[0])) {
    // Triangular cascade 1/(z − p1) → 1/(z − p2): eigenvalues exactly p1, p2.
    const double p1 = poles[0].real();
    const double p2 = poles[1].real();
    s.A << p1, 0.0, 1.0, p2;
    s.B << 1.0, 0.0;
    const double c1 = n(1) + n(2) * (p1 + p2);
    const double c2 = n(0) - n(2) * p1 * p2 + c1 * p2;
    s.C << c1, c2;
    return s;
  }
  // Rotation form [[a, b], [−b, a]]: eigenvalues exactly a ± jb.
  const double a = poles[0].real();
  const double b = std::abs(poles[0].imag());
  s.A << a, b, -b, a;
  s.B << 0.0, 1.0;
  const double c1 = n(1) + 2.0 * a * n(2);
  const double c0 = n(0) - n(2) * (a * a + b * b);
  s.C << (c0 + c1 * a) / b, c1;
  return s;
}

Polynomial polynomial_from_roots(const ComplexVector& roots) {
  return Polynomial::from_roots(roots, 1.0);
}

// A double real root (W1's (s + 0.01)² reaches K as one) is split by rounding into a pair
// p ± δ, real or complex, with δ/|p| ≈ √eps·cond. A "complex pair" with |Im| ≤ 1e-4·|p| has a
// damping ratio above 1 − 5e-9: it is a double real root, and treating it as one changes the
// response by (Im/Re)² < 1e-8 relative. Realized as two real poles it gets first-order
// sections instead of a near-DC complex section that no format can hold.
ComplexVector snap_double_roots(const ComplexVector& roots) {
  ComplexVector out;
  for (const Complex& r : roots) {
    if (r.imag() != 0.0 && std::abs(r.imag()) <= 1e-4 * std::abs(r)) {
      out.emplace_back(r.real(), 0.0);
    } else {
      out.push_back(r);
    }
  }
  return out;
}

// Λ_d (zeros exactly at e^{±jkω0T}, one pair per harmonic held), IMU = A_d/Λ_d and
// G_A,d = G_m·IMU with A_d cancelled exactly. In z, IMU = z^{2m−3} A_d(z)/Λ_d(z) for m pairs
// and the third-order plant: a pole at the origin for one pair, 2m − 3 zeros there for more.
void set_internal_model_blocks(DiscreteDesign& d, const std::vector<double>& omegas) {
  const double t = d.sample_time;
  ComplexVector unit_circle;
  for (const double w : omegas) {
    const Complex im = std::polar(1.0, w * t);
    unit_circle.push_back(im);
    unit_circle.push_back(std::conj(im));
  }
  d.lambda = Zpk{unit_circle, {}, 1.0, t};
  d.internal_model = Zpk{d.plant.poles, unit_circle, 1.0, t};
  const int degree_difference =
      static_cast<int>(d.plant.poles.size()) - static_cast<int>(unit_circle.size());
  for (int i = 0; i < degree_difference; ++i) d.internal_model.poles.emplace_back(0.0, 0.0);
  for (int i = 0; i < -degree_difference; ++i) d.internal_model.zeros.emplace_back(0.0, 0.0);
  d.augmented = d.plant_measured;
  for (const Complex& p : d.plant.poles) remove_one(d.augmented.poles, p);
  d.augmented.poles.insert(d.augmented.poles.end(), unit_circle.begin(), unit_circle.end());
  for (int i = 0; i < degree_difference; ++i) d.augmented.poles.emplace_back(0.0, 0.0);
  for (int i = 0; i < -degree_difference; ++i) {
    const auto origin = std::find(d.augmented.poles.begin(), d.augmented.poles.end(), Complex(0.0));
    if (origin != d.augmented.poles.end()) {
      d.augmented.poles.erase(origin);
    } else {
      d.augmented.zeros.emplace_back(0.0, 0.0);
    }
  }
}

// Lemma 2 (13) and G'_A = G_A on a grid that leaves out every internal-model frequency (both
// sides infinite there). 1 − F is taken as the inverse of the block the firmware runs,
// IMU = (1 − F)^-1; forming 1 − (A_d − Λ_d)/A_d instead costs eps·|A_d/Λ_d| of rounding
// (≈1e-9 near a 5 Hz ω0 at 20 kHz), which is arithmetic, not the identity.
void check_lemma2(DiscreteDesign& d, const std::vector<double>& omegas) {
  const double t = d.sample_time;
  d.lemma2_max_rel_residual = 0.0;
  d.augmented_max_rel_residual = 0.0;
  const double nyquist = M_PI / t;
  for (int i = 0; i <= 400; ++i) {
    const double w = 2.0 * M_PI * 0.1 * std::pow(0.98 * nyquist / (2.0 * M_PI * 0.1), i / 400.0);
    if (std::any_of(omegas.begin(), omegas.end(),
                    [&](double wk) { return std::abs(w - wk) < 1e-6 * wk; }))
      continue;
    const Complex one_minus_f = 1.0 / frequency_response(d.internal_model, w);
    const Complex lhs =
        frequency_response(d.theta2, w) / (one_minus_f + frequency_response(d.theta1, w));
    const Complex rhs = frequency_response(d.plant_measured, w) / one_minus_f;
    d.lemma2_max_rel_residual =
        std::max(d.lemma2_max_rel_residual, std::abs(lhs - rhs) / std::abs(rhs));
    const Complex ga = frequency_response(d.augmented, w);
    d.augmented_max_rel_residual =
        std::max(d.augmented_max_rel_residual, std::abs(ga - rhs) / std::abs(rhs));
  }
}

}  // namespace

Zpk continuous_zpk(const StateSpace& system) {
  const lti::SisoZerosAndGain zg = lti::siso_zeros_and_gain(system);
  Zpk h;
  h.zeros = cleaned(snap_double_roots(cleaned(zg.zeros)));
  h.poles = cleaned(snap_double_roots(cleaned(lti::poles(system))));
  h.gain = zg.gain;
  h.sample_time = 0.0;
  return h;
}

Zpk zoh_zpk(const StateSpace& continuous, double sample_time) {
  const StateSpace sys = lti::balance_states(continuous);
  const Eigen::Index n = sys.states();
  // exp([[A, B], [0, 0]] T) = [[Φ, Γ], [0, I]]
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(n + 1, n + 1);
  augmented.topLeftCorner(n, n) = sys.A * sample_time;
  augmented.topRightCorner(n, 1) = sys.B * sample_time;
  const Eigen::MatrixXd e = augmented.exp();
  StateSpace d;
  d.A = e.topLeftCorner(n, n);
  d.B = e.topRightCorner(n, 1);
  d.C = sys.C;
  d.D = sys.D;
  d.sample_time = sample_time;
  const lti::SisoZerosAndGain zg = lti::siso_zeros_and_gain(d);
  Zpk h;
  h.zeros = cleaned(zg.zeros);
  for (const Complex& p : cleaned(lti::poles(sys))) h.poles.push_back(std::exp(p * sample_time));
  h.poles = cleaned(h.poles);
  h.gain = zg.gain;
  h.sample_time = sample_time;
  return h;
}

Zpk zoh_zpk(const TransferFunction& continuous, double sample_time) {
  return zoh_zpk(lti::to_state_space(continuous), sample_time);
}

Zpk tustin_zpk(const Zpk& c, double sample_time, double prewarp) {
  if (c.zeros.size() > c.poles.size()) throw std::invalid_argument("tustin: improper system");
  const double k =
      prewarp > 0.0 ? prewarp / std::tan(prewarp * sample_time / 2.0) : 2.0 / sample_time;
  Zpk d;
  d.sample_time = sample_time;
  Complex gain = c.gain;
  for (const Complex& z : c.zeros) {
    gain *= (k - z);
    d.zeros.push_back((k + z) / (k - z));
  }
  for (const Complex& p : c.poles) {
    gain /= (k - p);
    d.poles.push_back((k + p) / (k - p));
  }
  for (std::size_t i = c.zeros.size(); i < c.poles.size(); ++i) d.zeros.emplace_back(-1.0, 0.0);
  d.zeros = cleaned(d.zeros);
  d.poles = cleaned(d.poles);
  d.gain = gain.real();
  return d;
}

Complex evaluate(const Zpk& h, Complex x) {
  Complex v = h.gain;
  for (const Complex& z : h.zeros) v *= (x - z);
  for (const Complex& p : h.poles) v /= (x - p);
  return v;
}

Complex frequency_response(const Zpk& h, double omega) {
  if (h.sample_time > 0.0) return evaluate(h, std::polar(1.0, omega * h.sample_time));
  return evaluate(h, Complex(0.0, omega));
}

Zpk multiply(const Zpk& a, const Zpk& b) {
  if (a.sample_time != b.sample_time) throw std::invalid_argument("multiply: sample times differ");
  Zpk out = a;
  out.zeros.insert(out.zeros.end(), b.zeros.begin(), b.zeros.end());
  out.poles.insert(out.poles.end(), b.poles.begin(), b.poles.end());
  out.gain = a.gain * b.gain;
  return out;
}

Zpk reciprocal(const Zpk& h) {
  return Zpk{h.poles, h.zeros, 1.0 / h.gain, h.sample_time};
}

Zpk delay(double sample_time) {
  Zpk d;
  d.poles = {Complex(0.0, 0.0)};
  d.gain = 1.0;
  d.sample_time = sample_time;
  return d;
}

StateSpace cascade_state_space(const Zpk& h) {
  if (h.zeros.size() > h.poles.size()) throw std::invalid_argument("cascade: improper system");
  const lti::RealAndPairedRoots poles = lti::split_conjugate_pairs(h.poles);
  const lti::RealAndPairedRoots zeros = lti::split_conjugate_pairs(h.zeros);
  struct Section {
    ComplexVector poles;
    ComplexVector zeros;
  };
  std::vector<Section> sections;
  for (const Complex& c : poles.upper) sections.push_back({{c, std::conj(c)}, {}});
  for (std::size_t i = 0; i + 1 < poles.real.size(); i += 2) {
    sections.push_back({{Complex(poles.real[i]), Complex(poles.real[i + 1])}, {}});
  }
  if (poles.real.size() % 2 == 1) sections.push_back({{Complex(poles.real.back())}, {}});
  std::size_t next = 0;
  for (const Complex& c : zeros.upper) {
    while (next < sections.size() &&
           (sections[next].poles.size() < 2 || !sections[next].zeros.empty())) {
      ++next;
    }
    if (next == sections.size()) throw std::logic_error("cascade: no slot for a zero pair");
    sections[next].zeros = {c, std::conj(c)};
    ++next;
  }
  std::size_t slot = 0;
  for (double r : zeros.real) {
    while (slot < sections.size() && sections[slot].zeros.size() >= sections[slot].poles.size()) {
      ++slot;
    }
    if (slot == sections.size()) throw std::logic_error("cascade: no slot for a zero");
    sections[slot].zeros.emplace_back(r, 0.0);
  }
  StateSpace out = lti::gain_system(Eigen::MatrixXd::Constant(1, 1, h.gain), h.sample_time);
  for (const Section& s : sections) {
    const Polynomial numerator = polynomial_from_roots(s.zeros);
    std::vector<double> ascending = numerator.coefficients();
    out = lti::series(out, section_state_space(s.poles, ascending, h.sample_time));
  }
  return out;
}

TransferFunction to_transfer_function(const Zpk& h) {
  if (h.sample_time > 0.0) {
    return TransferFunction::discrete_in_z(h.gain * polynomial_from_roots(h.zeros),
                                           polynomial_from_roots(h.poles), h.sample_time);
  }
  return TransferFunction(h.gain * polynomial_from_roots(h.zeros), polynomial_from_roots(h.poles));
}

Zpk discretize_stabilizer(const Zpk& k, const ContinuousDesign& design,
                          const DiscreteDesign& discrete) {
  // Tustin(Λ) cancels Λ_d below only for the single pair prewarped at ω0; the paper-shape
  // stand-in, the only user, exists for the single internal model.
  if (design.harmonics.size() != 1) {
    throw std::invalid_argument("Tustin(K·A/Λ) is built for the single internal model only");
  }
  const double t = discrete.sample_time;
  const double w0 = design.omega0_rad_s;
  const double c = w0 / std::tan(w0 * t / 2.0);
  Zpk kd = tustin_zpk(k, t, w0);
  const auto minus_one = std::find(kd.zeros.begin(), kd.zeros.end(), Complex(-1.0, 0.0));
  if (minus_one == kd.zeros.end()) {
    throw std::invalid_argument(
        "the stabilizer K must be strictly proper: K·A/Λ is otherwise improper");
  }
  kd.zeros.erase(minus_one);
  Complex gain = kd.gain / (c * c + w0 * w0);  // Tustin(Λ): Π(c − λ) over λ = ±jω0
  const ComplexVector plant_poles = cleaned(design.plant_a.roots());
  for (const Complex& p : plant_poles) {
    gain *= (c - p);
    kd.zeros.push_back((c + p) / (c - p));  // Tustin(A)
  }
  kd.zeros = cleaned(kd.zeros);
  // Λ_d/A_d: the unit-circle zeros cancel Tustin(Λ); A_d's poles are the ZOH plant poles, and
  // the degree difference of A_d and Λ_d in z^-1 is a zero at the origin.
  for (const Complex& p : discrete.plant.poles) kd.poles.push_back(p);
  const int degree_difference = static_cast<int>(discrete.plant.poles.size()) - 2;
  for (int i = 0; i < degree_difference; ++i) kd.zeros.emplace_back(0.0, 0.0);
  kd.gain = gain.real();
  return kd;
}

DiscreteDesign discretize(const DesignSpec& spec, const ContinuousDesign& design,
                          const AntiwindupDesign& antiwindup) {
  DiscreteDesign d;
  const double t = 1.0 / spec.sampling.rate_hz;
  d.sample_time = t;
  d.computation_delay = spec.sampling.computation_delay;
  d.omega0_rad_s = design.omega0_rad_s;

  d.plant = zoh_zpk(design.plant, t);
  d.plant_measured = d.computation_delay ? multiply(delay(t), d.plant) : d.plant;

  const std::vector<double> omegas = harmonic_omegas(spec.reference);
  set_internal_model_blocks(d, omegas);

  // θ̃1_d = ZOH(37); θ1_d = θ̃1_d Λ_d/A_d = θ̃1_d / IMU.
  d.theta1_tilde = zoh_zpk(antiwindup.theta1_tilde, t);
  d.theta1 = multiply(d.theta1_tilde, reciprocal(d.internal_model));

  // θ2_d = G_m (1 + θ̃1_d): the zeros of den + num of θ̃1_d.
  const Polynomial den = polynomial_from_roots(d.theta1_tilde.poles);
  const Polynomial num = d.theta1_tilde.gain * polynomial_from_roots(d.theta1_tilde.zeros);
  Zpk one_plus;
  one_plus.zeros = cleaned((den + num).roots());
  one_plus.poles = d.theta1_tilde.poles;
  one_plus.gain = (den + num).leading_coefficient();
  one_plus.sample_time = t;
  d.theta2 = multiply(d.plant_measured, one_plus);

  d.z_theta1 = times_z(d.theta1);
  d.z_theta2 = times_z(d.theta2);
  d.z_plant_measured = times_z(d.plant_measured);

  // F_d = (A_d − Λ_d)/A_d in z^-1: both normalized to a leading 1, so the difference has no
  // constant term (strictly causal).
  const TransferFunction a_over_one = to_transfer_function(
      Zpk{{}, d.plant.poles, 1.0, t});  // 1/A_d(z) in z^-1 storage: 1/(1 + a1 q + ...)
  const Polynomial a_d = a_over_one.denominator() / a_over_one.denominator().coefficient(0);
  const Polynomial lambda_d = lambda_d_polynomial(omegas, t);
  d.f = TransferFunction(a_d - lambda_d, a_d, t);

  check_lemma2(d, omegas);
  return d;
}

DiscreteDesign with_internal_model_factors(const DiscreteDesign& design, const Zpk& factors,
                                           const std::vector<double>& omegas) {
  DiscreteDesign d = design;
  d.internal_model = multiply(d.internal_model, factors);
  d.augmented = multiply(d.augmented, factors);
  d.theta1 = multiply(d.theta1, reciprocal(factors));
  d.z_theta1 = times_z(d.theta1);
  // 1 − F_d = 1/IMU: F_d = (A_d·Π_k N_k − Λ_d)/(A_d·Π_k N_k) in z^-1, N_k = 1 + c1 z^-1 + c0 z^-2.
  const TransferFunction n_of_q = to_transfer_function(factors);  // Π_k N_k(z)/z², in z^-1
  const Polynomial a_d = d.f.denominator();
  const Polynomial lambda_d = a_d - d.f.numerator();
  const Polynomial a_n = a_d * (n_of_q.numerator() / n_of_q.denominator().coefficient(0));
  d.f = TransferFunction(a_n - lambda_d, a_n, d.sample_time);
  check_lemma2(d, omegas);
  return d;
}

}  // namespace nanoservo::design::model
