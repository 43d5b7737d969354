#pragma once
// One closed-loop run of a scenario case: describes it (scenario_loop.hpp: the plant's stage
// physics, hysteresis preset and calibration, DAC, encoder, disturbances, the firmware's
// configuration) and steps the firmware's ServoApp on a SimBoard in lockstep (the closed loop of
// nanoservo/closed_loop/), with the paper's indices (Sec. V-B) over the window.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "controller_source.hpp"
#include "nanoservo/supervisor/supervisor.hpp"
#include "scenario.hpp"

namespace nanoservo::sim {

struct RunRequest {
  std::string aw = "robust";    // none | wp | robust
  std::string numeric = "f32";  // f32 | q31
  std::string stage_preset;     // empty: the scenario's
  bool interference = false;    // force the scenario's [interference] on
  // The true stage's static gain relative to the identified stage's (its force constant κ
  // scaled after the hysteresis calibration), in [0.5, 2]: a plant the adaptive mode's model
  // gain must find (tools/design/README.md, "Adaptive internal-model control").
  double stage_gain = 1.0;
  bool keep_trace = true;
  // Replaces the supervisor's limits, which are otherwise the firmware's defaults scaled to the
  // scenario's encoder. For characterizations only: widening the encoder-jump and travel limits
  // shows whether a transient the supervisor stops would have stayed bounded (sim/README.md,
  // "Fig. 17"). The runner's own divergence checks (|e| > 20 um after t0, position outside
  // [-10, 110] um) still apply.
  std::optional<supervisor::SupervisorConfig> supervisor;
  // false: |e| > 20 um after t0 still makes the run diverged (the first crossing in
  // Metrics::divergence), but the run goes on, so the indices measure the whole window and show
  // how large an orbit beyond the limit is (with `supervisor` widened: report_depth_sweep.hpp).
  // Leaving the position range always ends the run.
  bool stop_at_error_limit = true;
};

// Indices over [t0, t0 + T_f]. The tracking error is e = r - y with y the true stage position
// in the encoder's frame (what a perfect sensor would read), so the 1.2 nm quantization and
// the sensor noise do not count as tracking error; the controller's own e (r - y_lin with the
// measured y) is in the trace.
struct Metrics {
  double e_m_nm = 0.0;
  double l2_nm = 0.0;
  double sat_u_m_v = 0.0;  // largest excursion of u beyond [sigma1, sigma2]
  bool diverged = false;
  std::string divergence;  // why and when, empty if not diverged
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double cpu_s = 0.0;  // this thread's CPU time for the loop (the machine may be shared)
  std::int64_t samples = 0;
  double ns_per_sample = 0.0;
  double u_min_v = 0.0;  // over the window
  double u_max_v = 0.0;
  double saturated_fraction = 0.0;  // share of window samples with u outside the bounds
  // Where e_m was reached: the first window sample with the largest |e| (its time as in the
  // trace's t, r there, and e with its sign), so a report can tell where the extreme sits
  // (e.g. at the reference minimum, where u clips at sigma1) without the trace.
  double e_m_t_s = 0.0;
  double e_m_r_um = 0.0;
  double e_m_signed_nm = 0.0;
  std::int64_t window_samples = 0;
  // Window samples with u below sigma1 and above sigma2 (together the saturated_fraction's).
  std::int64_t clipped_low_samples = 0;
  std::int64_t clipped_high_samples = 0;
  double measured_e_m_nm = 0.0;  // max |r - y_measured| (encoder incl. noise)
  std::uint32_t q31_saturations = 0;
  bool nonfinite = false;
  std::string fault;  // the supervisor's latched fault and when, empty if none
  // A triangle reference's scan indices (scan_metrics.hpp): e_m and L2[e] over the window's
  // samples in the central scan_fraction of each scan line.
  bool scan = false;
  double scan_fraction = 0.0;
  double scan_e_m_nm = 0.0;
  double scan_l2_nm = 0.0;
  std::int64_t scan_samples = 0;
  // The adaptive mode's model gain ĝ (tools/design/README.md, "Adaptive internal-model
  // control"): at the end of the run and its range over the window (gain_initial elsewhere).
  double model_gain_end = 0.0;
  double model_gain_window_min = 0.0;
  double model_gain_window_max = 0.0;
  bool model_gain_finite = true;  // ĝ finite at every sample
};

struct TraceRow {
  double t, r, y_true, y, e, e_ctrl, y_d, y_lin, u_lin, u_d, u, u_m, u_tilde, drive_v, h_v,
      interference_v;
};

struct StageInfo {
  std::string preset;
  double load_g = 0.0;
  double resonance_scale = 1.0;
  double damping_factor = 1.0;
  double gain_compensation = 1.0;
  double zero_offset_um = 0.0;
  double resonance_hz = 0.0;
  double sigma1_v = 0.0;
  double sigma2_v = 10.0;
  bool computation_delay = true;
  bool interference = false;
};

struct RunResult {
  std::string scenario;
  std::string case_label;
  std::string aw;
  std::string numeric;
  double t0_s = 0.0;
  double tf_s = 0.0;
  double reference_min_um = 0.0;  // the sine's range after its ramp: offset -+ amplitude
  double reference_max_um = 0.0;
  Metrics metrics;
  StageInfo stage;
  std::string controller_origin;
  bool fixed_layout = false;  // the app ran the generated design's fixed layout
  std::vector<TraceRow> trace;
  // The adaptive mode's model gain ĝ at each trace row (empty in the other modes), beside the
  // rows so that TraceRow keeps its 128 bytes.
  std::vector<double> model_gain_trace;
};

// Throws ScenarioError for a request that cannot run (unknown mode, missing controller format).
RunResult run_case(const Scenario& scenario, const CaseSpec& spec, const RunRequest& request,
                   const ControllerSet& controllers);

// The cases of a scenario (one nominal case when it has none).
std::vector<CaseSpec> scenario_cases(const Scenario& scenario);

}  // namespace nanoservo::sim
