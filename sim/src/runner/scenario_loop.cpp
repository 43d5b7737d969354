#include "scenario_loop.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "nanoservo/blob/describe_blob_error.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/config/toml_table_reader.hpp"

namespace nanoservo::sim {
namespace {

using config::format_number;

// The scenario's [interference] as the firmware's test-signal injection (ServoApp owns the
// generator, TrackingController adds d ahead of its saturation block, as the paper's model
// does): off unless enabled. start_s counts from the first tracking sample, as the reference.
closed_loop::LoopInjection injection(const InterferenceSpec& d, bool enabled) {
  closed_loop::LoopInjection c;
  if (!enabled) return c;
  c.shape =
      d.shape == "sine" ? reference::InjectionShape::kSine : reference::InjectionShape::kPulse;
  c.amplitude_v = d.amplitude_v;
  c.frequency_hz = d.frequency_hz;
  c.width_s = d.width_s;
  c.start_s = d.start_s;
  return c;
}

std::vector<double> output_disturbance_table(const OutputDisturbanceSpec& d, double fs) {
  if (d.shape == "step") return {d.amplitude_um * 1e-6};
  const auto length = static_cast<std::size_t>(std::llround(fs / d.frequency_hz));
  std::vector<double> table(length);
  for (std::size_t i = 0; i < length; ++i) {
    table[i] =
        d.amplitude_um * 1e-6 *
        std::sin(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(length));
  }
  return table;
}

// The supervisor's limits are in encoder counts, its defaults for the 1.2 nm encoder; a
// scenario with another resolution keeps their physical values (travel -5 ... 120 um, a jump
// of 2.4 um per sample).
supervisor::SupervisorConfig supervisor_for_resolution(double resolution_nm) {
  const double scale = supervisor::SupervisorConfig::kDefaultCountNm / resolution_nm;
  supervisor::SupervisorConfig c;
  c.travel_min_counts =
      static_cast<std::int32_t>(std::llround(static_cast<double>(c.travel_min_counts) * scale));
  c.travel_max_counts =
      static_cast<std::int32_t>(std::llround(static_cast<double>(c.travel_max_counts) * scale));
  c.max_encoder_step_counts = static_cast<std::uint32_t>(
      std::llround(static_cast<double>(c.max_encoder_step_counts) * scale));
  return c;
}

// The coefficients as the firmware receives them: a blob (controller.bin format), with the
// scenario's actuator bounds, through ServoApp::load_coefficients.
void write_scenario_blob(const ControllerSet& set, const Scenario& scenario,
                         closed_loop::LoopInput& in) {
  ControllerF32 f32 = set.coefficients.f32;
  ControllerQ31 q31 = set.coefficients.q31;
  for (float* sigma : {&f32.sigma1_v, &q31.sigma1_v})
    *sigma = static_cast<float>(scenario.actuator.sigma1_v);
  for (float* sigma : {&f32.sigma2_v, &q31.sigma2_v})
    *sigma = static_cast<float>(scenario.actuator.sigma2_v);
  blob::BlobContents contents;
  if (set.coefficients.has_f32) contents.f32 = &f32;
  if (set.coefficients.has_q31) contents.q31 = &q31;
  const blob::BlobResult result = blob::serialize_coefficient_blob(contents, in.blob);
  if (!result.ok()) {
    throw ScenarioError("controller " + set.origin + " with sigma = [" +
                        std::to_string(scenario.actuator.sigma1_v) + ", " +
                        std::to_string(scenario.actuator.sigma2_v) +
                        "] V: " + blob::describe(result));
  }
  in.blob_size = static_cast<std::uint32_t>(result.size);
}

// The encoder, homed (count 0 at rest with 0 V), with the scenario's faults in samples.
closed_loop::LoopSensor loop_sensor(const Scenario& scenario, double zero_offset_m) {
  const SensorSpec& sensor = scenario.sensor;
  const double fs = scenario.sample_rate_hz;
  closed_loop::LoopSensor s;
  s.um_per_count = sensor.resolution_nm * 1e-3;
  EncoderParameters& encoder = s.encoder;
  encoder.resolution_m = sensor.resolution_nm * 1e-9;
  encoder.noise_rms_m = sensor.noise_rms_nm * 1e-9;
  encoder.noise_seed = sensor.seed;
  encoder.zero_offset_m = zero_offset_m;
  if (sensor.jump_at_s) {
    encoder.jump_at_sample = std::llround(*sensor.jump_at_s * fs);
    encoder.jump_counts =
        static_cast<std::int32_t>(std::llround(sensor.jump_nm / sensor.resolution_nm));
  }
  if (sensor.lost_from_s) {
    encoder.lost_from_sample = std::llround(*sensor.lost_from_s * fs);
    // A loss that outlasts the run is a loss to its end (and its sample count stays finite).
    encoder.lost_samples = std::llround(std::min(sensor.lost_for_s, scenario.duration_s) * fs);
  }
  return s;
}

closed_loop::LoopRun loop_run(const Scenario& scenario, const RunRequest& request) {
  const double fs = scenario.sample_rate_hz;
  closed_loop::LoopRun run;
  run.numeric =
      request.numeric == "q31" ? closed_loop::LoopNumeric::kQ31 : closed_loop::LoopNumeric::kF32;
  run.mode = parse_mode(request.aw);
  run.sample_rate_hz = fs;
  run.total_samples = std::llround(scenario.duration_s * fs);
  run.window_first = std::llround(scenario.t0_s * fs);
  run.window_last = std::llround((scenario.t0_s + scenario.tf_s) * fs);
  return run;
}

closed_loop::LoopReference loop_reference(const Scenario& scenario) {
  closed_loop::LoopReference ref;
  const bool triangle = scenario.reference.waveform == "triangle";
  ref.waveform = triangle ? reference::Waveform::kTriangle : reference::Waveform::kSine;
  ref.turnaround_fraction = triangle ? scenario.reference.turnaround_fraction : 0.0;
  ref.amplitude_um = scenario.reference.amplitude_um;
  ref.offset_um = scenario.reference.offset_um;
  ref.frequency_hz = scenario.reference.frequency_hz;
  ref.phase_rad = scenario.reference.phase_rad;
  ref.ramp_samples =
      static_cast<std::uint32_t>(std::llround(scenario.reference.ramp_s * scenario.sample_rate_hz));
  return ref;
}

// The hysteresis calibration (gain compensation, homing) belongs to the stage as identified;
// the case's variation and load then change its mechanics.
void build_stage(const Scenario& scenario, const CaseSpec& spec, const std::string& preset,
                 double stage_gain, ScenarioLoop& loop) {
  BoucWenParameters hysteresis;
  try {
    hysteresis = hysteresis_preset(preset);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string("--stage: ") + e.what());
  }
  loop.stage_preset = preset;
  loop.calibration = calibrate_hysteresis(hysteresis, stage::kIdentifiedPhysics);
  loop.physics =
      varied_physics({spec.load_g, spec.resonance_scale, spec.damping_factor}, loop.calibration);
  loop.physics.force_per_volt_n_per_v *= stage_gain;
  closed_loop::LoopStage& stage = loop.input.stage;
  stage.matrices =
      discretize(loop.physics, 1.0 / scenario.sample_rate_hz, scenario.stage.sub_steps);
  stage.hysteresis = hysteresis;
  stage.initial = rest_state(loop.calibration);  // at rest at 0 V on the loop: reads 0
}

}  // namespace

AntiwindupMode parse_mode(const std::string& aw) {
  if (aw == "none") return AntiwindupMode::kNone;
  if (aw == "wp") return AntiwindupMode::kWestonPostlethwaite;
  if (aw == "robust") return AntiwindupMode::kRobust;
  if (aw == "adaptive") return AntiwindupMode::kAdaptive;
  throw ScenarioError("--aw '" + aw + "': expected none, wp, robust or adaptive");
}

void check_request(const Scenario& scenario, const RunRequest& request,
                   const ControllerSet& controllers) {
  parse_mode(request.aw);
  if (!(request.stage_gain >= 0.5 && request.stage_gain <= 2.0)) {
    throw ScenarioError("--stage-gain " + format_number(request.stage_gain) +
                        ": expected a value in [0.5, 2]");
  }
  if (request.numeric != "f32" && request.numeric != "q31") {
    throw ScenarioError("--numeric '" + request.numeric + "': expected f32 or q31");
  }
  const bool q31 = request.numeric == "q31";
  if (q31 ? !controllers.coefficients.has_q31 : !controllers.coefficients.has_f32) {
    throw ScenarioError("controller " + controllers.origin + " has no " + request.numeric +
                        " coefficients");
  }
  // The coefficients are discrete-time: at another rate the internal model sits at another
  // frequency and K is another controller. The blob carries the rate it was designed for.
  const double designed_hz = q31 ? controllers.coefficients.q31.sample_rate_hz
                                 : controllers.coefficients.f32.sample_rate_hz;
  if (!same_sample_rate(static_cast<float>(scenario.sample_rate_hz),
                        static_cast<float>(designed_hz))) {
    throw ScenarioError(scenario.source +
                        ": [run] sample_rate_hz = " + format_number(scenario.sample_rate_hz) +
                        " Hz, but controller " + controllers.origin + " was designed for " +
                        format_number(designed_hz) + " Hz");
  }
}

ScenarioLoop describe_loop(const Scenario& scenario, const CaseSpec& spec,
                           const RunRequest& request, const ControllerSet& controllers) {
  check_request(scenario, request, controllers);
  ScenarioLoop loop;
  build_stage(scenario, spec,
              request.stage_preset.empty() ? scenario.stage.preset : request.stage_preset,
              request.stage_gain, loop);
  closed_loop::LoopInput& in = loop.input;
  in.run = loop_run(scenario, request);
  in.actuator.dac.sigma1_v = scenario.actuator.sigma1_v;
  in.actuator.dac.sigma2_v = scenario.actuator.sigma2_v;
  in.actuator.computation_delay = scenario.actuator.computation_delay;
  in.sensor = loop_sensor(scenario, loop.calibration.zero_offset_m);
  in.reference = loop_reference(scenario);
  // The interference is the firmware's injection, not a plant input.
  loop.interference = request.interference || scenario.interference.enabled;
  in.injection = injection(scenario.interference, loop.interference);
  in.supervisor = request.supervisor ? *request.supervisor
                                     : supervisor_for_resolution(scenario.sensor.resolution_nm);
  if (scenario.output_disturbance.enabled) {
    loop.output_disturbance_m =
        output_disturbance_table(scenario.output_disturbance, scenario.sample_rate_hz);
  }
  loop.output_disturbance_start =
      std::llround(scenario.output_disturbance.start_s * scenario.sample_rate_hz);
  write_scenario_blob(controllers, scenario, in);
  return loop;
}

PlantSetup ScenarioLoop::plant_setup() const {
  return closed_loop::plant_setup(input,
                                  PeriodicSignal(output_disturbance_m, output_disturbance_start));
}

void write_window_metrics(const closed_loop::WindowIndices& window, double sample_rate_hz,
                          Metrics& m) {
  const std::int64_t n = window.window_samples;
  m.e_m_nm = window.e_m_nm;
  m.e_m_t_s = static_cast<double>(window.e_m_sample) / sample_rate_hz;  // as the trace's t
  m.e_m_r_um = window.e_m_r_um;
  m.e_m_signed_nm = window.e_m_signed_nm;
  m.measured_e_m_nm = window.measured_e_m_nm;
  m.sat_u_m_v = window.sat_u_m_v;
  m.l2_nm = n > 0 ? std::sqrt(window.sum_e2_um2 / static_cast<double>(n)) * 1e3 : 0.0;
  m.saturated_fraction =
      n > 0 ? static_cast<double>(window.saturated_samples) / static_cast<double>(n) : 0.0;
  m.window_samples = n;
  m.clipped_low_samples = window.clipped_low_samples;
  m.clipped_high_samples = window.saturated_samples - window.clipped_low_samples;
  m.u_min_v = window.u_min_v;
  m.u_max_v = window.u_max_v;
}

}  // namespace nanoservo::sim
