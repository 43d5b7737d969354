#include "nanoservo/design/model/antiwindup_search.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {

using lti::Complex;
using lti::Polynomial;
using lti::TransferFunction;

namespace {

constexpr double kGolden = 0.6180339887498949;
constexpr int kDimensions = 4;
using Point = std::array<double, kDimensions>;  // γ0, g, log10 ω, log10 ζ

// Fixed search effort: the result depends on the design file only (no tolerance-based stop).
constexpr int kIterationsPerStart = 160;
// The multiplier range of the certificate, in units of the slowest θ̃1 time constant.
constexpr double kMultiplierRangeTimeConstants = 20.0;

struct Box {
  Point lo{};
  Point hi{};
  Point clamp(Point x) const {
    for (int i = 0; i < kDimensions; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
    return x;
  }
};

Theta1Parameters parameters_of(const Point& x) {
  return {x[0], x[1], std::pow(10.0, x[2]), std::pow(10.0, x[3])};
}

// θ̃1's poles must decay no slower than 1/beta_max_s and be no faster than 1/beta_min_s, the
// range (37)'s β box gives: a slower tail would outlast the cost's settling window
// (dead_zone_cost.cpp), a faster pole the loop rate.
struct PoleRange {
  double slowest_rad_s = 0.0;
  double fastest_rad_s = 0.0;
};
PoleRange pole_range(const Theta1Parameters& p) {
  if (p.zeta < 1.0) return {p.zeta * p.omega_rad_s, p.omega_rad_s};
  const double r = std::sqrt(p.zeta * p.zeta - 1.0);
  return {p.omega_rad_s / (p.zeta + r), p.omega_rad_s * (p.zeta + r)};
}

struct Objective {
  const SaturationLoopModel* model = nullptr;
  const std::vector<SaturationEvent>* events = nullptr;
  const std::vector<EventResponse>* wp = nullptr;
  double dead_zone_ratio_max = 0.0;
  double slowest_rad_s = 0.0;
  double fastest_rad_s = 0.0;
  int evaluations = 0;
  // How far (in decades) p's poles leave that range; 0 inside.
  double pole_range_excess(const Theta1Parameters& p) const {
    const PoleRange r = pole_range(p);
    return std::max(0.0, std::log10(slowest_rad_s / r.slowest_rad_s)) +
           std::max(0.0, std::log10(r.fastest_rad_s / fastest_rad_s));
  }
  // Outside the certified set the value rises with the shortfall, so that the simplex is
  // pushed back into the set instead of stalling on a flat penalty.
  double operator()(const Point& x) {
    ++evaluations;
    const Theta1Parameters p = parameters_of(x);
    const double outside = pole_range_excess(p);
    if (outside > 0.0) return 2.0e3 + outside;
    const TransferFunction t = theta1_tilde_of(p);
    const double margin = popov_certificate(t).min_margin;
    if (margin < kPopovMarginFloor) return 1.0e3 + (kPopovMarginFloor - margin);
    const SaturationCost c = saturation_cost(*model, t, *events, *wp);
    if (c.dead_zone_ratio > dead_zone_ratio_max) {
      return 1.0e2 + (c.dead_zone_ratio - dead_zone_ratio_max);
    }
    return c.total;
  }
};

// Nelder–Mead (reflection 1, expansion 2, contraction and shrink 1/2) inside a box.
Point nelder_mead(Objective& f, const Box& box, const Point& start, int iterations, double* best) {
  std::array<Point, kDimensions + 1> s{};
  std::array<double, kDimensions + 1> v{};
  for (int i = 0; i <= kDimensions; ++i) {
    s[i] = start;
    if (i > 0) s[i][i - 1] += (start[i - 1] + 0.25 <= box.hi[i - 1]) ? 0.25 : -0.25;
    s[i] = box.clamp(s[i]);
    v[i] = f(s[i]);
  }
  const auto along = [&](const Point& c, const Point& w, double t) {
    Point p{};
    for (int k = 0; k < kDimensions; ++k) p[k] = c[k] + t * (w[k] - c[k]);
    return box.clamp(p);
  };
  for (int it = 0; it < iterations; ++it) {
    std::array<int, kDimensions + 1> order{};
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return v[a] < v[b]; });
    const int worst = order[kDimensions];
    Point c{};
    for (int i = 0; i < kDimensions; ++i) {
      for (int k = 0; k < kDimensions; ++k) c[k] += s[order[i]][k] / kDimensions;
    }
    const Point r = along(c, s[worst], -1.0);
    const double fr = f(r);
    if (fr < v[order[0]]) {
      const Point e = along(c, s[worst], -2.0);
      const double fe = f(e);
      s[worst] = fe < fr ? e : r;
      v[worst] = std::min(fe, fr);
    } else if (fr < v[order[kDimensions - 1]]) {
      s[worst] = r;
      v[worst] = fr;
    } else {
      const Point k = along(c, s[worst], fr < v[worst] ? -0.5 : 0.5);
      const double fk = f(k);
      if (fk < std::min(fr, v[worst])) {
        s[worst] = k;
        v[worst] = fk;
      } else {
        for (int i = 1; i <= kDimensions; ++i) {
          s[order[i]] = along(s[order[0]], s[order[i]], 0.5);
          v[order[i]] = f(s[order[i]]);
        }
      }
    }
  }
  const auto b = static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
  *best = v[b];
  return s[b];
}

// f (39) for any θ̃1: the peak of |W (1 + θ̃1)| on a dense log grid (report only).
double robustness_of(const AdditiveUncertaintySpec& w, const TransferFunction& t) {
  double peak = 0.0;
  for (int i = 0; i <= 2400; ++i) {
    const double omega = std::pow(10.0, -1.0 + 8.0 * i / 2400.0);
    const Complex s(0.0, omega);
    const Complex wv =
        w.k0 * (1.0 + w.alpha_s * s) / (((s + w.alpha2) * s + w.alpha1) * s + w.alpha0);
    peak = std::max(peak, std::abs(wv * (1.0 + t.frequency_response(omega))));
  }
  return peak;
}

// Prop. 1's θ̃1, W-P (θ̃1 = 0), and four shapes at or below the plant's resonance ω_p: with g < 0
// and ζ ≤ 1, 1 + θ̃1 has a zero pair near ω_p (G·M damped, Theta1Parameters), with and without
// DC gain.
std::vector<Point> start_points(const AntiwindupDesign& prop1, double resonance_rad_s) {
  const double a = prop1.alpha_s;
  const double b = prop1.beta_s;
  const double lw = std::log10(resonance_rad_s);
  return {
      {prop1.gamma, 0.0, -0.5 * std::log10(a * b), std::log10((a + b) / (2.0 * std::sqrt(a * b)))},
      {0.0, 0.0, lw, 0.0},
      {0.0, -1.5, lw, 0.0},
      {0.0, -1.0, lw, std::log10(0.5)},
      {-0.5, -1.0, lw, 0.0},
      {1.0, -1.0, lw - 0.3, 0.0},
  };
}

// The lightly damped pair of the plant: the poles of A with the largest |Im|.
double plant_resonance(const ContinuousDesign& c) {
  double w = 0.0;
  double im = -1.0;
  for (const Complex& p : c.plant_a.roots()) {
    if (std::abs(p.imag()) > im) {
      im = std::abs(p.imag());
      w = std::abs(p);
    }
  }
  return w;
}

}  // namespace

TransferFunction theta1_tilde_of(const Theta1Parameters& p) {
  const double w = p.omega_rad_s;
  return TransferFunction(Polynomial::from_descending({p.mid_gain / w, p.gamma0}),
                          Polynomial::from_descending({1.0 / (w * w), 2.0 * p.zeta / w, 1.0}));
}

PopovCheck popov_certificate(const TransferFunction& t) {
  PopovCheck check;
  for (int i = 0; i <= 800; ++i) {
    const double omega = std::pow(10.0, -2.0 + 10.0 * i / 800.0);
    const Complex h = t.frequency_response(omega);
    check.omega_rad_s.push_back(omega);
    check.popov_x.push_back(h.real());
    check.popov_y.push_back(omega * h.imag());
  }
  const auto margin = [&](double q) {
    double m = 1.0e300;
    for (std::size_t i = 0; i < check.popov_x.size(); ++i) {
      m = std::min(m, 1.0 + check.popov_x[i] - q * check.popov_y[i]);
    }
    return m;
  };
  double slowest = 0.0;
  for (const Complex& p : t.poles()) slowest = std::max(slowest, 1.0 / std::abs(p.real()));
  double a = 0.0;
  double b = kMultiplierRangeTimeConstants * slowest;
  for (int i = 0; i < 60; ++i) {
    const double c = b - kGolden * (b - a);
    const double d = a + kGolden * (b - a);
    if (margin(c) > margin(d)) {
      b = d;
    } else {
      a = c;
    }
  }
  const double q = margin(0.0) >= margin(0.5 * (a + b)) ? 0.0 : 0.5 * (a + b);
  check.multiplier_s = q;
  check.min_margin = margin(q);
  check.satisfied_numerically = check.min_margin > 0.0;
  // No closed form for the richer θ̃1: the analytic flag states what was checked, the grid with
  // the multiplier above, clear of the floor the search keeps.
  check.satisfied_analytically = check.min_margin >= kPopovMarginFloor;
  return check;
}

double discrete_circle_margin(const TransferFunction& t, double sample_time) {
  const Zpk d = zoh_zpk(t, sample_time);
  double m = 1.0e300;
  for (int i = 0; i <= 2000; ++i) {
    const double omega = (M_PI / sample_time) * std::pow(10.0, -6.0 + 6.0 * i / 2000.0);
    m = std::min(m, 1.0 + frequency_response(d, omega).real());
  }
  return m;
}

AntiwindupDesign antiwindup_of(const ContinuousDesign& c, const TransferFunction& t) {
  AntiwindupDesign out;
  out.theta1_tilde = t;
  out.popov = popov_certificate(t);
  const Polynomial& n = t.numerator();
  const Polynomial& q = t.denominator();
  out.theta1 = TransferFunction(n * c.lambda, q * c.plant_a);
  out.theta2 = TransferFunction(c.plant_b * (q + n), q * c.plant_a);
  return out;
}

OptimizedAntiwindup optimize_antiwindup(const DesignSpec& spec, const ContinuousDesign& continuous,
                                        const AntiwindupDesign& prop1, AntiwindupDesign* design) {
  OptimizedAntiwindup o;
  const SaturationLoopModel model = saturation_loop_model(spec, continuous);
  o.events = saturation_events();
  o.wp = wp_responses(model, o.events);
  const AntiwindupSpec& a = spec.antiwindup;
  Objective f{
      &model, &o.events, &o.wp, a.dead_zone_ratio_max, 1.0 / a.beta_max_s, 1.0 / a.beta_min_s};
  // γ0 down to −1 (the DC Popov limit (38)), g on both sides; ω over the bandwidths the β box
  // allows; ζ from 0.2 (lightly damped) to 5.
  Box box;
  box.lo = {-1.0, -4.0, -std::log10(a.beta_max_s), std::log10(0.2)};
  box.hi = {a.gamma_max, a.gamma_max, -std::log10(a.beta_min_s), std::log10(5.0)};
  Point best{};
  double best_value = 1.0e300;
  const std::vector<Point> starts = start_points(prop1, plant_resonance(continuous));
  for (const Point& start : starts) {
    double value = 0.0;
    const Point x = nelder_mead(f, box, box.clamp(start), kIterationsPerStart, &value);
    if (value < best_value) {
      best_value = value;
      best = x;
    }
  }
  o.parameters = parameters_of(best);

  o.starts = static_cast<int>(starts.size());
  o.iterations_per_start = kIterationsPerStart;
  o.evaluations = f.evaluations;
  const TransferFunction t = theta1_tilde_of(o.parameters);
  o.cost = saturation_cost(model, t, o.events, o.wp);
  o.prop1_cost = saturation_cost(model, prop1.theta1_tilde, o.events, o.wp);
  o.prop1_f = prop1.f_min;
  o.f = robustness_of(spec.uncertainty, t);
  o.discrete_circle_margin = discrete_circle_margin(t, model.sample_time);
  *design = antiwindup_of(continuous, t);
  design->gamma = prop1.gamma;
  design->alpha_s = prop1.alpha_s;
  design->beta_s = prop1.beta_s;
  design->f_min = prop1.f_min;
  design->f_without_theta = prop1.f_without_theta;
  design->continuous_gamma = prop1.continuous_gamma;
  design->continuous_beta_s = prop1.continuous_beta_s;
  design->continuous_f_min = prop1.continuous_f_min;
  return o;
}

}  // namespace nanoservo::design::model
