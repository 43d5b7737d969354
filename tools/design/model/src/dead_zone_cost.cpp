#include "nanoservo/design/model/dead_zone_cost.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {

namespace {

// Settling before a sinusoid's measured period, and the window after an overdrive starts: five
// time constants of the slowest θ̃1 pole the search allows (1/β ≥ 1/(10 ms), [antiwindup]
// beta_max_s of the shipped files) plus the plant's.
constexpr double kSettleS = 0.060;

// x' = A x + B u, y = C x + D u on fixed arrays: the optimizer runs some 1e7 of these steps.
// θ̃1 has two states and the ZOH plant three.
constexpr int kMaxStates = 4;
struct SmallLti {
  int n = 0;
  std::array<double, kMaxStates * kMaxStates> a{};
  std::array<double, kMaxStates> b{}, c{}, x{};
  double d = 0.0;
  double output(double u) const {
    double y = d * u;
    for (int i = 0; i < n; ++i) y += c[i] * x[i];
    return y;
  }
  void update(double u) {
    std::array<double, kMaxStates> next{};
    for (int i = 0; i < n; ++i) {
      double s = b[i] * u;
      for (int j = 0; j < n; ++j) s += a[i * n + j] * x[j];
      next[i] = s;
    }
    x = next;
  }
};

SmallLti small_lti(const StateSpace& s) {
  SmallLti out;
  out.n = static_cast<int>(s.states());
  if (out.n > kMaxStates) throw std::invalid_argument("dead-zone cost: more than 4 states");
  for (int i = 0; i < out.n; ++i) {
    for (int j = 0; j < out.n; ++j) out.a[i * out.n + j] = s.A(i, j);
    out.b[i] = s.B(i, 0);
    out.c[i] = s.C(0, i);
  }
  out.d = s.D(0, 0);
  return out;
}

struct EventInput {
  std::size_t samples = 0;
  std::size_t window_start = 0;
  double bound = 0.0;
};

EventInput event_input(const SaturationLoopModel& m, const SaturationEvent& e) {
  const double t = m.sample_time;
  EventInput in;
  if (e.kind == SaturationEventKind::kSinusoid) {
    in.bound = 1.0 - e.depth;
    const auto period = static_cast<std::size_t>(std::lround(2.0 * M_PI / (m.omega0_rad_s * t)));
    const auto settle = static_cast<std::size_t>(std::ceil(kSettleS / (period * t)));
    in.window_start = settle * period;
    in.samples = in.window_start + period;
  } else {
    in.bound = 0.0;
    in.samples = static_cast<std::size_t>(std::lround((e.duration_s + kSettleS) / t));
  }
  return in;
}

double command(const SaturationLoopModel& m, const SaturationEvent& e, std::size_t n) {
  if (e.kind == SaturationEventKind::kSinusoid) {
    return std::cos(m.omega0_rad_s * m.sample_time * static_cast<double>(n));
  }
  if (e.kind == SaturationEventKind::kPulse) {
    return static_cast<double>(n) * m.sample_time < e.duration_s ? 1.0 : -1.0;
  }
  return 1.0;
}

}  // namespace

std::vector<SaturationEvent> saturation_events() {
  std::vector<SaturationEvent> events;
  for (double depth : {0.01, 0.02, 0.05, 0.10}) {
    events.push_back({SaturationEventKind::kSinusoid, depth, 0.0,
                      "sine " + std::to_string(static_cast<int>(std::lround(100 * depth))) + " %"});
  }
  events.push_back({SaturationEventKind::kPulse, 0.0, 0.001, "pulse 1 ms"});
  events.push_back({SaturationEventKind::kPulse, 0.0, 0.005, "pulse 5 ms"});
  events.push_back({SaturationEventKind::kSustained, 0.0, 0.0, "sustained"});
  return events;
}

SaturationLoopModel saturation_loop_model(const DesignSpec& spec, const ContinuousDesign& design) {
  SaturationLoopModel m;
  m.sample_time = 1.0 / spec.sampling.rate_hz;
  m.omega0_rad_s = design.omega0_rad_s;
  m.plant_delay_samples = spec.sampling.computation_delay ? 1 : 0;
  const SmallLti g = small_lti(cascade_state_space(zoh_zpk(design.plant, m.sample_time)));
  m.plant_a.assign(g.a.begin(), g.a.begin() + g.n * g.n);
  m.plant_b.assign(g.b.begin(), g.b.begin() + g.n);
  m.plant_c.assign(g.c.begin(), g.c.begin() + g.n);
  m.plant_d = g.d;
  return m;
}

namespace {

// θ̃1's ZOH image as the loop runs it; empty (n = 0, zero output) for W-P.
SmallLti theta_lti(const SaturationLoopModel& m, const lti::TransferFunction& theta) {
  if (theta.numerator().is_zero()) return {};
  return small_lti(cascade_state_space(zoh_zpk(theta, m.sample_time)));
}

EventResponse run_event(const SaturationLoopModel& m, SmallLti th, const SaturationEvent& event) {
  const bool wp = th.n == 0;
  SmallLti g;
  g.n = static_cast<int>(m.plant_b.size());
  std::copy(m.plant_a.begin(), m.plant_a.end(), g.a.begin());
  std::copy(m.plant_b.begin(), m.plant_b.end(), g.b.begin());
  std::copy(m.plant_c.begin(), m.plant_c.end(), g.c.begin());
  g.d = m.plant_d;
  const EventInput in = event_input(m, event);
  double held = 0.0;  // the deficit of the previous sample, with the computation delay
  EventResponse r;
  double sum_sq = 0.0;
  for (std::size_t n = 0; n < in.samples; ++n) {
    const double v = wp ? 0.0 : th.output(0.0);  // θ̃1_d is strictly proper: no algebraic loop
    const double u = command(m, event, n) - v;
    const double dead = std::max(0.0, u - in.bound);
    if (!wp) th.update(dead);
    double deficit = dead + v;  // u_L − u_m = (1 + θ̃1) ũ
    if (m.plant_delay_samples > 0) std::swap(deficit, held);
    const double error = g.output(deficit);
    g.update(deficit);
    if (n < in.window_start) continue;
    r.error_peak = std::max(r.error_peak, std::abs(error));
    r.dead_zone_peak = std::max(r.dead_zone_peak, dead);
    sum_sq += error * error;
  }
  r.error_rms = std::sqrt(sum_sq / static_cast<double>(in.samples - in.window_start));
  return r;
}

}  // namespace

EventResponse simulate_event(const SaturationLoopModel& m, const lti::TransferFunction& theta,
                             const SaturationEvent& event) {
  return run_event(m, theta_lti(m, theta), event);
}

std::vector<EventResponse> wp_responses(const SaturationLoopModel& model,
                                        const std::vector<SaturationEvent>& events) {
  std::vector<EventResponse> out;
  for (const SaturationEvent& e : events) out.push_back(simulate_event(model, {}, e));
  return out;
}

SaturationCost saturation_cost(const SaturationLoopModel& model, const lti::TransferFunction& theta,
                               const std::vector<SaturationEvent>& events,
                               const std::vector<EventResponse>& wp) {
  SaturationCost c;
  const SmallLti th = theta_lti(model, theta);
  for (std::size_t i = 0; i < events.size(); ++i) {
    const EventResponse r = run_event(model, th, events[i]);
    c.total += (r.error_peak / wp[i].error_peak + r.error_rms / wp[i].error_rms) / 2.0;
    if (events[i].kind == SaturationEventKind::kSinusoid) {
      c.dead_zone_ratio = std::max(c.dead_zone_ratio, r.dead_zone_peak / wp[i].dead_zone_peak);
    }
    c.events.push_back(r);
  }
  c.total /= static_cast<double>(events.size());
  return c;
}

}  // namespace nanoservo::design::model
