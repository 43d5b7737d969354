#include "nanoservo/design/model/dead_zone_cost.hpp"

#include <algorithm>
#include <cmath>

#include "nanoservo/design/model/discrete_design.hpp"

namespace nanoservo::design::model {

namespace {

// Settling before a sinusoid's measured period, and the window after an overdrive starts: five
// time constants of the slowest θ̃1 pole the search allows (1/β ≥ 1/(10 ms), [antiwindup]
// beta_max_s of the shipped files) plus the plant's.
constexpr double kSettleS = 0.060;

// x' = A x + B u, y = C x + D u on plain arrays: the optimizer runs millions of these steps.
struct SmallLti {
  int n = 0;
  std::vector<double> a, b, c, x, next;
  double d = 0.0;
  double output(double u) const {
    double y = d * u;
    for (int i = 0; i < n; ++i) y += c[i] * x[i];
    return y;
  }
  void update(double u) {
    for (int i = 0; i < n; ++i) {
      double s = b[i] * u;
      for (int j = 0; j < n; ++j) s += a[i * n + j] * x[j];
      next[i] = s;
    }
    x.swap(next);
  }
};

SmallLti small_lti(const StateSpace& s) {
  SmallLti out;
  out.n = static_cast<int>(s.states());
  for (int i = 0; i < out.n; ++i) {
    for (int j = 0; j < out.n; ++j) out.a.push_back(s.A(i, j));
    out.b.push_back(s.B(i, 0));
    out.c.push_back(s.C(0, i));
  }
  out.d = s.D(0, 0);
  out.x.assign(out.n, 0.0);
  out.next.assign(out.n, 0.0);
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
  m.plant_a = g.a;
  m.plant_b = g.b;
  m.plant_c = g.c;
  m.plant_d = g.d;
  return m;
}

EventResponse simulate_event(const SaturationLoopModel& m, const lti::TransferFunction& theta,
                             const SaturationEvent& event) {
  const bool wp = theta.numerator().is_zero();
  SmallLti th;
  if (!wp) th = small_lti(cascade_state_space(zoh_zpk(theta, m.sample_time)));
  SmallLti g;
  g.n = static_cast<int>(m.plant_b.size());
  g.a = m.plant_a;
  g.b = m.plant_b;
  g.c = m.plant_c;
  g.d = m.plant_d;
  g.x.assign(g.n, 0.0);
  g.next.assign(g.n, 0.0);
  const EventInput in = event_input(m, event);
  std::vector<double> pending(static_cast<std::size_t>(m.plant_delay_samples), 0.0);
  EventResponse r;
  double sum_sq = 0.0;
  for (std::size_t n = 0; n < in.samples; ++n) {
    const double v = wp ? 0.0 : th.output(0.0);  // θ̃1_d is strictly proper: no algebraic loop
    const double u = command(m, event, n) - v;
    const double dead = std::max(0.0, u - in.bound);
    if (!wp) th.update(dead);
    double deficit = dead + v;  // u_L − u_m = (1 + θ̃1) ũ
    if (!pending.empty()) {
      pending.push_back(deficit);
      deficit = pending.front();
      pending.erase(pending.begin());
    }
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
  for (std::size_t i = 0; i < events.size(); ++i) {
    const EventResponse r = simulate_event(model, theta, events[i]);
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
