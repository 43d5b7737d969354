#include "nanoservo/design/hinf/uncertainty_weight.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "nanoservo/design/hinf/nelder_mead.hpp"
#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::design::hinf {
namespace {

constexpr double kPi = std::numbers::pi;
using Complex = std::complex<double>;

lti::TransferFunction plant_of(const stage::StageCoefficients& c) {
  return lti::TransferFunction::continuous_descending({c.b0}, {1.0, c.a2, c.a1, c.a0});
}

stage::StagePhysics physics_of(const lti::TransferFunction& nominal) {
  const auto n = nominal.normalized();
  if (n.denominator().degree() != 3 || n.numerator().degree() != 0)
    throw std::invalid_argument(
        "the stage uncertainty set needs a plant b0/(s³ + a2 s² + a1 s + a0)");
  return stage::physics_from_coefficients(
      {n.denominator().coefficient(2), n.denominator().coefficient(1),
       n.denominator().coefficient(0), n.numerator().coefficient(0)});
}

// Shape parameters, 4 per section, all logarithms so that every ζ and ω stays positive:
// {ln ωz, ln ωp, ln ζz, ln ζp}.
struct Shape {
  std::vector<double> x;
  [[nodiscard]] std::size_t sections() const { return x.size() / 4; }
  // Parameter k (0: ωz, 1: ωp, 2: ζz, 3: ζp) of section i.
  [[nodiscard]] double value(std::size_t i, std::size_t k) const { return std::exp(x[4 * i + k]); }
};

// The shape's factors as {ωz², 2ζzωz, ωp², 2ζpωp}, evaluated once per objective call.
struct ShapeFactors {
  std::vector<std::array<double, 4>> f;
  explicit ShapeFactors(const Shape& s) {
    for (std::size_t i = 0; i < s.sections(); ++i) {
      const double wz = s.value(i, 0), wp = s.value(i, 1);
      f.push_back({wz * wz, 2.0 * s.value(i, 2) * wz, wp * wp, 2.0 * s.value(i, 3) * wp});
    }
  }
  // |Π (ωz² − ω² + j2ζzωzω)/(ωp² − ω² + j2ζpωpω)| in real arithmetic (the fit's inner loop).
  [[nodiscard]] double magnitude(double w) const {
    double num = 1.0, den = 1.0;
    const double w2 = w * w;
    for (const auto& c : f) {
      const double rz = c[0] - w2, iz = c[1] * w;
      const double rp = c[2] - w2, ip = c[3] * w;
      num *= rz * rz + iz * iz;
      den *= rp * rp + ip * ip;
    }
    return std::sqrt(num / den);
  }
};

// ζ and ω kept in a sane box (0.02 ≤ ζ ≤ 2, 0.1 Hz ≤ ω/2π ≤ 10·top): outside it the objective
// is +inf, which Nelder–Mead treats as a wall.
bool in_box(const Shape& s, double top) {
  for (std::size_t i = 0; i < s.sections(); ++i) {
    for (std::size_t k = 0; k < 2; ++k) {
      const double w = s.value(i, k);
      if (w < 2.0 * kPi * 0.1 || w > 10.0 * top) return false;
    }
    for (std::size_t k = 2; k < 4; ++k) {
      const double z = s.value(i, k);
      if (z < 0.02 || z > 2.0) return false;
    }
  }
  return true;
}

struct Objective {
  const ErrorEnvelope& env;
  double overbound;
  double weight_sum = 0.0;
  double top = 0.0;

  // g = overbound · max(W_Δ/|shape|); J = Σ W_Δ ln(g|shape|/W_Δ) / Σ W_Δ.
  [[nodiscard]] double gain(const Shape& s) const {
    const ShapeFactors h(s);
    double g = 0.0;
    for (std::size_t i = 0; i < env.omega_rad_s.size(); ++i)
      g = std::max(g, env.magnitude[i] / h.magnitude(env.omega_rad_s[i]));
    return overbound * g;
  }
  [[nodiscard]] double operator()(const Shape& s) const {
    if (!in_box(s, top)) return std::numeric_limits<double>::infinity();
    const ShapeFactors h(s);
    std::vector<double>& m = scratch;
    m.resize(env.omega_rad_s.size());
    double g = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      m[i] = h.magnitude(env.omega_rad_s[i]);
      g = std::max(g, env.magnitude[i] / m[i]);
    }
    g *= overbound;
    double j = 0.0;
    for (std::size_t i = 0; i < m.size(); ++i) {
      const double d = env.magnitude[i];
      if (d > 0.0) j += d * std::log(g * m[i] / d);
    }
    return j / weight_sum;
  }
  mutable std::vector<double> scratch;
};

}  // namespace

std::vector<lti::TransferFunction> uncertainty_members(const lti::TransferFunction& nominal_plant,
                                                       const StageUncertaintySet& set) {
  if (!(set.load_max_kg >= 0.0) || !(set.resonance_scale_min > 0.0) ||
      !(set.resonance_scale_min <= set.resonance_scale_max) || set.load_points < 2 ||
      set.resonance_points < 2)
    throw std::invalid_argument("bad stage uncertainty set");
  const stage::StagePhysics base = physics_of(nominal_plant);
  std::vector<lti::TransferFunction> out;
  for (int i = 0; i < set.load_points; ++i) {
    const double kg = set.load_max_kg * i / (set.load_points - 1);
    out.push_back(plant_of(stage::coefficients_with_load(kg, base)));
  }
  for (int i = 0; i < set.resonance_points; ++i) {
    const double r = set.resonance_scale_min + (set.resonance_scale_max - set.resonance_scale_min) *
                                                   i / (set.resonance_points - 1);
    out.push_back(plant_of(stage::coefficients_with_variation(r, 1.0, base)));
  }
  return out;
}

std::vector<double> envelope_grid(double sample_time, int points) {
  const double top = sample_time > 0.0 ? 0.999 * kPi / sample_time : 2.0 * kPi * 1e5;
  return lti::log_space(2.0 * kPi * 1.0, top, points);
}

ErrorEnvelope multiplicative_error_envelope(const lti::TransferFunction& nominal_plant,
                                            const StageUncertaintySet& set, double sample_time,
                                            const std::vector<double>& omega) {
  ErrorEnvelope e;
  e.omega_rad_s = omega;
  e.sample_time = sample_time;
  e.magnitude.assign(omega.size(), 0.0);
  const bool discrete = sample_time > 0.0;
  const auto response = [&](const lti::TransferFunction& g) {
    const lti::TransferFunction h = discrete ? lti::c2d_zoh(g, sample_time) : g;
    return h.frequency_response(omega);
  };
  const lti::ComplexVector nominal = response(nominal_plant);
  for (const lti::TransferFunction& member : uncertainty_members(nominal_plant, set)) {
    const lti::ComplexVector g = response(member);
    for (std::size_t i = 0; i < omega.size(); ++i)
      e.magnitude[i] = std::max(e.magnitude[i], std::abs(g[i] / nominal[i] - 1.0));
  }
  return e;
}

UncertaintyWeightFit fit_uncertainty_weight(const ErrorEnvelope& env, int sections,
                                            double overbound) {
  if (sections < 1 || sections > 3) throw std::invalid_argument("fit sections must be 1 to 3");
  if (!(overbound >= 1.0)) throw std::invalid_argument("fit overbound must be ≥ 1");
  if (env.omega_rad_s.size() < 10 || env.omega_rad_s.size() != env.magnitude.size())
    throw std::invalid_argument("error envelope needs at least 10 frequencies");
  UncertaintyWeightFit fit;
  fit.sections = sections;
  std::size_t peak = 0;
  for (std::size_t i = 0; i < env.magnitude.size(); ++i)
    if (env.magnitude[i] > env.magnitude[peak]) peak = i;
  fit.envelope_peak = env.magnitude[peak];
  fit.envelope_peak_hz = env.omega_rad_s[peak] / (2.0 * kPi);
  // Members equal to the nominal stage differ from it by rounding only (≈ 1e-15).
  if (!(fit.envelope_peak > 1e-9))
    throw std::invalid_argument("the uncertainty set is the nominal stage only");

  Objective f{env, overbound, 0.0, 0.0, {}};
  for (double d : env.magnitude) f.weight_sum += d;
  f.top = env.omega_rad_s.back();

  // Starts. (a) Resonances spread around the envelope peak, zeros a factor 3 below (the error
  // rises from DC like s or s² and levels off above the resonance). (b) When the envelope has
  // two lobes (the resonance moving down and up: a dip at the nominal resonance between them),
  // the two largest local maxima as resonances, one zero pair lightly damped at the dip
  // between them and the others a factor 3 below the lower lobe.
  std::vector<Shape> starts;
  const double wpk = env.omega_rad_s[peak];
  for (const double spread : {1.0, 1.3, 1.7}) {
    Shape s;
    for (int i = 0; i < sections; ++i) {
      const double offset = sections == 1 ? 1.0 : std::pow(spread, 2.0 * i / (sections - 1) - 1.0);
      s.x.insert(s.x.end(), {std::log(wpk * offset / 3.0), std::log(wpk * offset), std::log(0.7),
                             std::log(0.3)});
    }
    starts.push_back(s);
  }
  std::vector<std::size_t> maxima;
  for (std::size_t i = 1; i + 1 < env.magnitude.size(); ++i)
    if (env.magnitude[i] > env.magnitude[i - 1] && env.magnitude[i] >= env.magnitude[i + 1] &&
        env.magnitude[i] > 0.25 * fit.envelope_peak)
      maxima.push_back(i);
  std::sort(maxima.begin(), maxima.end(),
            [&](std::size_t a, std::size_t b) { return env.magnitude[a] > env.magnitude[b]; });
  if (sections >= 2 && maxima.size() >= 2) {
    const std::size_t lo = std::min(maxima[0], maxima[1]), hi = std::max(maxima[0], maxima[1]);
    std::size_t dip = lo;
    for (std::size_t i = lo; i <= hi; ++i)
      if (env.magnitude[i] < env.magnitude[dip]) dip = i;
    const double wl = env.omega_rad_s[lo], wh = env.omega_rad_s[hi], wd = env.omega_rad_s[dip];
    Shape s;
    s.x.insert(s.x.end(), {std::log(wl / 3.0), std::log(wl), std::log(0.9), std::log(0.15)});
    s.x.insert(s.x.end(), {std::log(wd), std::log(wh), std::log(0.3), std::log(0.15)});
    for (int i = 2; i < sections; ++i)
      s.x.insert(s.x.end(), {std::log(wh), std::log(wh), std::log(0.5), std::log(0.5)});
    starts.push_back(s);
  }
  Shape best;
  double best_value = std::numeric_limits<double>::infinity();
  for (Shape s : starts) {
    // Restarts from a fresh simplex around the best point guard against a collapsed simplex.
    for (int round = 0; round < 3; ++round) s = nelder_mead(f, s, round == 0 ? 0.3 : 0.1, 800);
    const double v = f(s);
    if (v < best_value) {
      best_value = v;
      best = s;
    }
  }
  const double g = f.gain(best);
  lti::TransferFunction w = lti::TransferFunction::constant(g);
  for (std::size_t i = 0; i < best.sections(); ++i) {
    const double wz = best.value(i, 0), wp = best.value(i, 1);
    const double zz = best.value(i, 2), zp = best.value(i, 3);
    w = w * lti::TransferFunction::continuous_descending({1.0, 2.0 * zz * wz, wz * wz},
                                                         {1.0, 2.0 * zp * wp, wp * wp});
  }
  fit.weight = w;
  fit.weighted_log_excess = best_value;
  fit.weight_high_frequency_gain = g;
  fit.overbound = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < env.omega_rad_s.size(); ++i)
    if (env.magnitude[i] > 0.0)
      fit.overbound = std::min(
          fit.overbound, std::abs(w.frequency_response(env.omega_rad_s[i])) / env.magnitude[i]);
  return fit;
}

}  // namespace nanoservo::design::hinf
