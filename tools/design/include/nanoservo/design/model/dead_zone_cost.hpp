#pragma once
// The cost the optimized antiwindup minimizes (tools/design/README.md, "Optimized antiwindup"):
// the response of the saturated loop to a fixed set of saturation events, on the design's own
// LTI model with the dead zone.
//
// With the nominal plant, Lemma 2 (13) splits the loop of Fig. 3 exactly into the linear loop
// (u_L, e_L, untouched by θ) and the nonlinear loop of the dead zone (12):
//   ũ = Dz(u_L − θ̃1 ũ),   e − e_L = G_m (1 + θ̃1) ũ,
// so the cost needs only G_m and θ̃1, never K. u_L is prescribed per event; the events are
// normalized to a unit command (the dead zone is positively homogeneous, so the ratios to W-P
// below do not depend on the command's size).
#include <string>
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/model/design_spec.hpp"

namespace nanoservo::design::model {

enum class SaturationEventKind {
  kSinusoid,   // u_L = cos(ω0 t), bound 1 − depth: the periodic overdrive of Table II
  kPulse,      // u_L = 1 for duration_s, then −1; bound 0: an overdrive step and back
  kSustained,  // u_L = 1 throughout; bound 0: a saturation that does not end
};

struct SaturationEvent {
  SaturationEventKind kind = SaturationEventKind::kSinusoid;
  double depth = 0.0;       // kSinusoid: overdrive as a fraction of the command amplitude
  double duration_s = 0.0;  // kPulse: length of the overdrive
  std::string label;        // for design.json, e.g. "sine 2 %"
};

// The fixed event set: sinusoidal overdrive at the reference frequency of 1, 2, 5 and 10 % of
// the amplitude, overdrive pulses of 1 and 5 ms, and a sustained overdrive.
[[nodiscard]] std::vector<SaturationEvent> saturation_events();

// Over the event's window (sinusoid: the last period, after 60 ms of settling; pulse and
// sustained: 60 ms from the start of the overdrive, plus the pulse).
struct EventResponse {
  double error_peak = 0.0;      // max |G_m (1 + θ̃1) ũ|, m per V of command
  double error_rms = 0.0;       // its RMS
  double dead_zone_peak = 0.0;  // max |ũ|, V per V of command
};

// G_m at the loop rate (ZOH plant, the computation delay if the file states it) as the
// nonlinear loop runs it.
struct SaturationLoopModel {
  double sample_time = 0.0;
  double omega0_rad_s = 0.0;
  int plant_delay_samples = 0;
  std::vector<double> plant_a;  // ZOH state space of G_d, row-major n×n
  std::vector<double> plant_b;
  std::vector<double> plant_c;
  double plant_d = 0.0;
};
[[nodiscard]] SaturationLoopModel saturation_loop_model(const DesignSpec& spec,
                                                        const ContinuousDesign& design);

// θ̃1 (continuous, strictly proper) run as its ZOH image; an empty θ̃1 (zero numerator) is W-P.
[[nodiscard]] EventResponse simulate_event(const SaturationLoopModel& model,
                                           const lti::TransferFunction& theta1_tilde,
                                           const SaturationEvent& event);

// J = mean over the events of (peak/peak_WP + rms/rms_WP)/2 of the error deviation: W-P
// (θ̃1 = 0) has J = 1. The dead-zone output is a constraint of the search, not a term of J
// (antiwindup_search.hpp): a gain on θ̃1 shrinks ũ at no cost to e, so as a term it would buy
// a small ũ instead of a small error.
struct SaturationCost {
  double total = 0.0;
  double dead_zone_ratio = 0.0;  // largest dead-zone peak / W-P's over the sinusoidal events
  std::vector<EventResponse> events;
};
[[nodiscard]] SaturationCost saturation_cost(const SaturationLoopModel& model,
                                             const lti::TransferFunction& theta1_tilde,
                                             const std::vector<SaturationEvent>& events,
                                             const std::vector<EventResponse>& wp);
// The W-P responses the ratios are taken against.
[[nodiscard]] std::vector<EventResponse> wp_responses(const SaturationLoopModel& model,
                                                      const std::vector<SaturationEvent>& events);

}  // namespace nanoservo::design::model
