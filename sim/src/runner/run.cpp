#include "run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <numbers>
#include <vector>

#include <unistd.h>

#include "fixed_layout_app.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/blob/describe_blob_error.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/sim/sim_board.hpp"
#include "nanoservo/supervisor/fault_codes.hpp"

namespace nanoservo::sim {
namespace {

using config::format_number;

constexpr double kDivergenceErrorUm = 20.0;
constexpr double kTravelMinUm = -10.0;
constexpr double kTravelMaxUm = 110.0;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

AntiwindupMode parse_mode(const std::string& aw) {
  if (aw == "none") return AntiwindupMode::kNone;
  if (aw == "wp") return AntiwindupMode::kWestonPostlethwaite;
  if (aw == "robust") return AntiwindupMode::kRobust;
  throw ScenarioError("--aw '" + aw + "': expected none, wp or robust");
}

// The scenario's [interference] as the firmware's test-signal injection (ServoApp owns the
// generator, TrackingController adds d ahead of its saturation block, as the paper's model
// does): off unless enabled. start_s counts from the first tracking sample, as the reference.
reference::InjectionConfig injection_config(const InterferenceSpec& d, bool enabled) {
  reference::InjectionConfig c;
  if (!enabled) return c;
  c.shape =
      d.shape == "sine" ? reference::InjectionShape::kSine : reference::InjectionShape::kPulse;
  c.amplitude_v = static_cast<float>(d.amplitude_v);
  c.frequency_hz = static_cast<float>(d.frequency_hz);
  c.width_s = static_cast<float>(d.width_s);
  c.start_s = static_cast<float>(d.start_s);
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

// Physical units per controller unit: 1 for F32 (um, V); for Q31 the full scales over 2^31.
struct PhysicalScale {
  double position = 1.0;
  double error = 1.0;
  double voltage = 1.0;
};

template <NumericFormat Format>
PhysicalScale physical_scale(const ControllerScaling& scaling) {
  PhysicalScale k;
  if constexpr (std::same_as<Format, Q31>) {
    constexpr double kOne = 2147483648.0;
    k.position = static_cast<double>(scaling.position_full_scale_um) / kOne;
    k.error = static_cast<double>(scaling.error_full_scale_um) / kOne;
    k.voltage = static_cast<double>(scaling.voltage_full_scale_v) / kOne;
  }
  return k;
}

// Signals of Fig. 3 in physical units (um, V) for the trace.
template <NumericFormat Format>
LoopSignals<double> physical(const LoopSignals<typename Format::Sample>& s,
                             const ControllerScaling& scaling) {
  const PhysicalScale k = physical_scale<Format>(scaling);
  const double p = k.position, e = k.error, v = k.voltage;
  LoopSignals<double> out{};
  out.r = static_cast<double>(s.r) * p;
  out.y = static_cast<double>(s.y) * p;
  out.y_d = static_cast<double>(s.y_d) * p;
  out.y_lin = static_cast<double>(s.y_lin) * p;
  out.e = static_cast<double>(s.e) * e;
  out.u_lin = static_cast<double>(s.u_lin) * v;
  out.u_d = static_cast<double>(s.u_d) * v;
  out.u = static_cast<double>(s.u) * v;
  out.u_m = static_cast<double>(s.u_m) * v;
  out.u_tilde = static_cast<double>(s.u_tilde) * v;
  return out;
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
std::vector<std::byte> scenario_blob(const ControllerSet& set, const Scenario& scenario) {
  ControllerF32 f32 = set.coefficients.f32;
  ControllerQ31 q31 = set.coefficients.q31;
  for (float* sigma : {&f32.sigma1_v, &q31.sigma1_v})
    *sigma = static_cast<float>(scenario.actuator.sigma1_v);
  for (float* sigma : {&f32.sigma2_v, &q31.sigma2_v})
    *sigma = static_cast<float>(scenario.actuator.sigma2_v);
  blob::BlobContents contents;
  if (set.coefficients.has_f32) contents.f32 = &f32;
  if (set.coefficients.has_q31) contents.q31 = &q31;
  std::vector<std::byte> bytes(blob::kMaxBlobBytes);
  const blob::BlobResult result = blob::serialize_coefficient_blob(contents, bytes);
  if (!result.ok()) {
    throw ScenarioError("controller " + set.origin + " with sigma = [" +
                        std::to_string(scenario.actuator.sigma1_v) + ", " +
                        std::to_string(scenario.actuator.sigma2_v) +
                        "] V: " + blob::describe(result));
  }
  bytes.resize(result.size);
  return bytes;
}

// What the firmware refused, named by the scenario's table and keys: ServoApp::configure only
// returns which of its parts failed, so the part's own check gives the reason.
template <NumericFormat Format>
std::string configure_failure(app::AppStatus status, const app::ServoConfig& config,
                              const ControllerScaling& scaling) {
  switch (status) {
    case app::AppStatus::kBadReference: {
      reference::ReferenceConfig ref = config.reference;
      ref.position_full_scale_um = scaling.position_full_scale_um;
      switch (reference::ReferenceGenerator<Format>::check(ref)) {
        case reference::ReferenceStatus::kNonFinite:
          return "[reference] amplitude_um, offset_um, frequency_hz or phase_rad does not fit a "
                 "float32";
        case reference::ReferenceStatus::kOutOfFullScale:
          return "[reference] offset_um + amplitude_um = " +
                 format_number(std::abs(ref.offset_um) + std::abs(ref.amplitude_um)) +
                 " um is not below the controller's Q31 position full scale of " +
                 format_number(ref.position_full_scale_um) + " um";
        default:
          return "[reference] rejected by the firmware's reference generator";
      }
    }
    case app::AppStatus::kBadInjection: {
      reference::InjectionConfig injection = config.injection;
      injection.sample_rate_hz = config.reference.sample_rate_hz;
      injection.voltage_full_scale_v = scaling.voltage_full_scale_v;
      switch (reference::InjectionGenerator<Format>::check(injection)) {
        case reference::InjectionStatus::kNonFinite:
          return "[interference] amplitude_v, frequency_hz, width_s or start_s does not fit a "
                 "float32";
        case reference::InjectionStatus::kBadFrequency:
          return "[interference] frequency_hz = " + format_number(injection.frequency_hz) +
                 " Hz: its period must be 2 to 2^30 samples at [run] sample_rate_hz";
        case reference::InjectionStatus::kBadWidth:
          return "[interference] width_s = " + format_number(injection.width_s) +
                 " s: the pulse must be 2 samples to one period long";
        case reference::InjectionStatus::kBadStart:
          return "[interference] start_s = " + format_number(injection.start_s) +
                 " s lies beyond 2^31 samples";
        case reference::InjectionStatus::kOutOfFullScale:
          return "[interference] amplitude_v = " + format_number(injection.amplitude_v) +
                 " V is not below the controller's Q31 voltage full scale of " +
                 format_number(injection.voltage_full_scale_v) + " V";
        default:
          return "[interference] rejected by the firmware's injection generator";
      }
    }
    case app::AppStatus::kBadConversion:
    case app::AppStatus::kBadSupervisor:
      return "[sensor] resolution_nm = " +
             format_number(static_cast<double>(config.um_per_count) * 1e3) +
             " nm: the firmware's count conversion or the supervisor's limits scaled to it are "
             "out of range";
    case app::AppStatus::kSampleRateMismatch:
      return "[run] sample_rate_hz = " +
             format_number(static_cast<double>(config.reference.sample_rate_hz)) +
             " Hz is not the rate the controller was designed for";
    default:
      return "rejected, status " + std::to_string(static_cast<int>(status));
  }
}

// App: AnyLayoutApp<Format> or FixedLayoutApp<Format> (fixed_layout_app.hpp, run_format).
template <NumericFormat Format, class App>
void run_loop(const Scenario& scenario, const RunRequest& request, const ControllerSet& set,
              const PlantSetup& plant_setup, double zero_offset_m, RunResult& result) {
  const double fs = scenario.sample_rate_hz;
  // The app latches the DAC itself (LatchTiming): the board adds no delay of its own. With the
  // computation delay the app latches at the tick instant (kNextTick), where the board's own
  // LDAC pulse latches the same code and lets the plant step before the firmware step
  // (sim_board.hpp: the same results, and the plant's arithmetic overlaps the firmware step).
  const bool latch_at_tick = scenario.actuator.computation_delay;
  SimBoard board(plant_setup, false, hal::kFirmwareUnderflow,
                 latch_at_tick ? DacLatch::kAtTick : DacLatch::kByFirmware);
  auto application = std::make_unique<App>(board);
  App& servo = *application;

  app::ServoConfig config;
  config.um_per_count = static_cast<float>(scenario.sensor.resolution_nm * 1e-3);
  config.supervisor = request.supervisor ? *request.supervisor
                                         : supervisor_for_resolution(scenario.sensor.resolution_nm);
  config.zero_count = 0;  // homed: count 0 at rest with 0 V (plant_setup.encoder.zero_offset_m)
  config.dac_full_scale_v = static_cast<float>(plant_setup.dac.span_v);
  config.latch = latch_at_tick ? app::LatchTiming::kNextTick : app::LatchTiming::kEndOfStep;
  config.mode = parse_mode(request.aw);
  config.rest_at_measured_position = true;
  reference::ReferenceConfig& ref = config.reference;
  ref.waveform = reference::Waveform::kSine;
  ref.amplitude_um = static_cast<float>(scenario.reference.amplitude_um);
  ref.offset_um = static_cast<float>(scenario.reference.offset_um);
  ref.frequency_hz = static_cast<float>(scenario.reference.frequency_hz);
  ref.phase_rad = static_cast<float>(scenario.reference.phase_rad);
  ref.sample_rate_hz = static_cast<float>(fs);
  ref.ramp_samples = static_cast<std::uint32_t>(std::llround(scenario.reference.ramp_s * fs));
  config.injection = injection_config(scenario.interference,
                                      request.interference || scenario.interference.enabled);
  const std::vector<std::byte> bytes = scenario_blob(set, scenario);
  if (const app::AppStatus status = servo.load_coefficients(bytes); status != app::AppStatus::kOk) {
    throw ScenarioError(
        "controller " + set.origin + " (" + Format::kName +
        ") rejected by ServoApp::load_coefficients: " + blob::describe(servo.last_blob_result()) +
        ", status " + std::to_string(static_cast<int>(status)));
  }
  if (const app::AppStatus status = servo.configure(config); status != app::AppStatus::kOk) {
    throw ScenarioError(
        scenario.source + ": " +
        configure_failure<Format>(status, config, servo.active_coefficients().scaling) +
        " (ServoApp::configure, " + Format::kName + ")");
  }
  if (!servo.arm()) throw ScenarioError("ServoApp::arm refused");
  const ControllerScaling scaling = servo.active_coefficients().scaling;
  const double injection_v_per_unit =
      std::same_as<Format, Q31> ? static_cast<double>(scaling.voltage_full_scale_v) / 2147483648.0
                                : 1.0;

  const auto total = static_cast<std::int64_t>(std::llround(scenario.duration_s * fs));
  const auto first = static_cast<std::int64_t>(std::llround(scenario.t0_s * fs));
  const auto last = static_cast<std::int64_t>(std::llround((scenario.t0_s + scenario.tf_s) * fs));
  const double sigma1 = scenario.actuator.sigma1_v;
  const double sigma2 = scenario.actuator.sigma2_v;

  Metrics& m = result.metrics;
  // The window's indices accumulate in locals, so they stay in registers across the call of
  // on_tick (a Metrics member would be stored and reloaded every sample), and are written back
  // after the loop. Same operations in the same order as on the members.
  double e_m_nm = 0.0;
  double measured_e_m_nm = 0.0;
  double sat_u_m_v = 0.0;
  double u_min_v = 1e300;
  double u_max_v = -1e300;
  double sum_e2 = 0.0;
  std::int64_t window_samples = 0;
  std::int64_t saturated = 0;
  // Where e_m was reached and the samples clipped at sigma1 go straight into the result: they
  // are written in rarely taken branches and never read in the loop, so they hold no register.
  m.e_m_t_s = 0.0;
  m.e_m_r_um = 0.0;
  m.e_m_signed_nm = 0.0;
  m.clipped_low_samples = 0;
  if (request.keep_trace) result.trace.reserve(static_cast<std::size_t>(total));
  // The metrics need only r, y and u of the controller's signals; the trace needs all of them.
  // F32 signals are in um and V already: the unit factor is 1 and x * 1.0 = x, so the F32 loop
  // converts without the multiply.
  const PhysicalScale scale = physical_scale<Format>(scaling);
  const auto physical_value = [](typename Format::Sample v, double unit) {
    if constexpr (std::same_as<Format, Q31>) {
      return static_cast<double>(v) * unit;
    } else {
      return static_cast<double>(v);
    }
  };

  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  std::int64_t n = 0;
  for (; n < total; ++n) {
    const double y_true = (board.plant().position_m() - zero_offset_m) * 1e6;
    board.begin_tick();
    servo.on_tick();
    board.end_tick();

    // r, y and u straight from the controller: signals() assembles all ten fields (a copy
    // through the stack every sample), which only the trace below needs.
    const auto& controller = servo.controller();
    const double r = physical_value(controller.reference(), scale.position);
    const double y = physical_value(controller.measured_position(), scale.position);
    const double u = physical_value(controller.command(), scale.voltage);
    const double e = r - y_true;
    const bool in_window = n >= first && n <= last;
    if (in_window) {
      // The same comparison as std::max(e_m_nm, |e|): the first sample of the largest |e|.
      // The branch is taken a few times after t0, then almost never.
      const double abs_e_nm = std::abs(e) * 1e3;
      if (e_m_nm < abs_e_nm) {
        e_m_nm = abs_e_nm;
        m.e_m_t_s = static_cast<double>(n) / fs;  // as the trace's t
        m.e_m_r_um = r;
        m.e_m_signed_nm = e * 1e3;
      }
      measured_e_m_nm = std::max(measured_e_m_nm, std::abs(r - y) * 1e3);
      sum_e2 += e * e;
      ++window_samples;
      const double excursion = std::max({u - sigma2, sigma1 - u, 0.0});
      sat_u_m_v = std::max(sat_u_m_v, excursion);
      if (excursion > 0.0) {
        ++saturated;
        if (u < sigma1) ++m.clipped_low_samples;  // else u > sigma2 (sigma1 < sigma2)
      }
      u_min_v = std::min(u_min_v, u);
      u_max_v = std::max(u_max_v, u);
    }
    if (request.keep_trace) {
      const LoopSignals<double> s = physical<Format>(controller.signals(), scaling);
      const PlantSample& p = board.plant().last();
      result.trace.push_back(
          TraceRow{static_cast<double>(n) / fs, r, y_true, s.y, e, s.e, s.y_d, s.y_lin, s.u_lin,
                   s.u_d, s.u, s.u_m, s.u_tilde, p.drive_v, p.hysteresis_v,
                   static_cast<double>(servo.last_injection()) * injection_v_per_unit});
    }
    // Outside [min, max], infinite or NaN (every comparison with NaN is false): one test.
    const bool out_of_travel = !(y_true >= kTravelMinUm && y_true <= kTravelMaxUm);
    const bool error_too_large = n >= first && std::abs(e) > kDivergenceErrorUm;
    const bool faulted = servo.supervisor().state() == supervisor::State::kFault;
    if (faulted && m.fault.empty()) {
      m.fault = std::string(supervisor::to_string(servo.supervisor().latched_fault())) +
                " at t = " + std::to_string(static_cast<double>(n) / fs) + " s";
    }
    if (out_of_travel || error_too_large) {
      const bool stop = out_of_travel || request.stop_at_error_limit;
      if (!m.diverged || stop) {  // the first crossing, and what ends the run
        const std::string reason =
            (out_of_travel ? "position " + std::to_string(y_true) + " um outside [-10, 110] um"
                           : "|e| = " + std::to_string(std::abs(e)) + " um > 20 um") +
            " at t = " + std::to_string(static_cast<double>(n) / fs) + " s";
        m.divergence = m.diverged ? m.divergence + "; then " + reason : reason;
        m.diverged = true;
      }
      if (stop) {
        ++n;
        break;
      }
    }
  }
  const auto stop = std::chrono::steady_clock::now();
  m.cpu_s = thread_cpu_seconds() - cpu_start;
  m.samples = n;
  m.simulated_s = static_cast<double>(n) / fs;
  m.wall_s = std::chrono::duration<double>(stop - start).count();
  m.ns_per_sample = n > 0 ? m.wall_s * 1e9 / static_cast<double>(n) : 0.0;
  m.e_m_nm = e_m_nm;
  m.measured_e_m_nm = measured_e_m_nm;
  m.sat_u_m_v = sat_u_m_v;
  m.l2_nm =
      window_samples > 0 ? std::sqrt(sum_e2 / static_cast<double>(window_samples)) * 1e3 : 0.0;
  m.saturated_fraction = window_samples > 0
                             ? static_cast<double>(saturated) / static_cast<double>(window_samples)
                             : 0.0;
  m.window_samples = window_samples;
  m.clipped_high_samples = saturated - m.clipped_low_samples;
  m.u_min_v = window_samples > 0 ? u_min_v : 0.0;
  m.u_max_v = window_samples > 0 ? u_max_v : 0.0;
  m.q31_saturations = servo.controller().saturation_count();
  m.nonfinite = servo.controller().nonfinite();
}

// The app built for the generated design's layout when the controller has exactly that shape
// (same results, fewer instructions: fixed_layout_app.hpp), the run-time cascades otherwise.
template <NumericFormat Format>
void run_format(const Scenario& scenario, const RunRequest& request, const ControllerSet& set,
                const PlantSetup& plant_setup, double zero_offset_m, RunResult& result) {
  const auto& coefficients = [&]() -> const auto& {
    if constexpr (std::same_as<Format, Q31>) {
      return set.coefficients.q31;
    } else {
      return set.coefficients.f32;
    }
  }
  ();
  result.fixed_layout = runs_fixed_layout(kFixedLayout<Format>, coefficients);
  if (result.fixed_layout) {
    run_loop<Format, FixedLayoutApp<Format>>(scenario, request, set, plant_setup, zero_offset_m,
                                             result);
  } else {
    run_loop<Format, AnyLayoutApp<Format>>(scenario, request, set, plant_setup, zero_offset_m,
                                           result);
  }
}

}  // namespace

std::vector<CaseSpec> scenario_cases(const Scenario& scenario) {
  if (!scenario.cases.empty()) return scenario.cases;
  CaseSpec nominal;
  nominal.label = "nominal";
  nominal.load_g = scenario.stage.load_g;
  nominal.resonance_scale = scenario.stage.resonance_scale;
  nominal.damping_factor = scenario.stage.damping_factor;
  return {nominal};
}

RunResult run_case(const Scenario& scenario, const CaseSpec& spec, const RunRequest& request,
                   const ControllerSet& controllers) {
  parse_mode(request.aw);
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
  // The trace holds every sample in memory (TraceRow, 128 bytes): refuse a run whose trace
  // cannot fit rather than fail in the middle of it.
  if (request.keep_trace) {
    const double bytes = scenario.duration_s * scenario.sample_rate_hz * sizeof(TraceRow);
    const double memory =
        static_cast<double>(sysconf(_SC_PHYS_PAGES)) * static_cast<double>(sysconf(_SC_PAGE_SIZE));
    if (memory > 0.0 && bytes > 0.5 * memory) {
      throw ScenarioError(scenario.source +
                          ": [run] duration_s = " + format_number(scenario.duration_s) +
                          " s needs a trace of " + format_number(bytes * 1e-9) +
                          " GB, more than half of this machine's " + format_number(memory * 1e-9) +
                          " GB; run it with --no-trace --no-plots (the metrics need no trace)");
    }
  }
  const std::string preset =
      request.stage_preset.empty() ? scenario.stage.preset : request.stage_preset;
  BoucWenParameters hysteresis;
  try {
    hysteresis = hysteresis_preset(preset);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(std::string("--stage: ") + e.what());
  }
  const double fs = scenario.sample_rate_hz;

  // The hysteresis calibration (gain compensation, homing) belongs to the stage as identified;
  // the variation and the load then change its mechanics.
  const HysteresisCalibration calibration =
      calibrate_hysteresis(hysteresis, stage::kIdentifiedPhysics);
  stage::StagePhysics physics =
      stage::with_variation(stage::kIdentifiedPhysics, spec.resonance_scale, spec.damping_factor);
  physics = stage::with_load(physics, spec.load_g * 1e-3);
  physics = calibrated_physics(physics, calibration);

  // The interference is the firmware's injection (run_loop), not a plant input.
  const bool interference = request.interference || scenario.interference.enabled;
  const std::vector<double> disturbance_samples =
      scenario.output_disturbance.enabled
          ? output_disturbance_table(scenario.output_disturbance, fs)
          : std::vector<double>{};

  PlantSetup setup;
  setup.matrices = discretize(physics, 1.0 / fs, scenario.stage.sub_steps);
  setup.hysteresis = hysteresis;
  setup.initial = sim::rest_state(calibration);  // at rest at 0 V on the loop: reads 0
  setup.dac.sigma1_v = scenario.actuator.sigma1_v;
  setup.dac.sigma2_v = scenario.actuator.sigma2_v;
  setup.encoder.resolution_m = scenario.sensor.resolution_nm * 1e-9;
  setup.encoder.noise_rms_m = scenario.sensor.noise_rms_nm * 1e-9;
  setup.encoder.noise_seed = scenario.sensor.seed;
  setup.encoder.zero_offset_m = calibration.zero_offset_m;
  if (scenario.sensor.jump_at_s) {
    setup.encoder.jump_at_sample = std::llround(*scenario.sensor.jump_at_s * fs);
    setup.encoder.jump_counts = static_cast<std::int32_t>(
        std::llround(scenario.sensor.jump_nm / scenario.sensor.resolution_nm));
  }
  if (scenario.sensor.lost_from_s) {
    setup.encoder.lost_from_sample = std::llround(*scenario.sensor.lost_from_s * fs);
    // A loss that outlasts the run is a loss to its end (and its sample count stays finite).
    setup.encoder.lost_samples =
        std::llround(std::min(scenario.sensor.lost_for_s, scenario.duration_s) * fs);
  }
  setup.output_disturbance_m =
      PeriodicSignal(disturbance_samples, std::llround(scenario.output_disturbance.start_s * fs));

  RunResult result;
  result.scenario = scenario.name;
  result.case_label = spec.label;
  result.aw = request.aw;
  result.numeric = request.numeric;
  result.t0_s = scenario.t0_s;
  result.tf_s = scenario.tf_s;
  result.reference_min_um = scenario.reference.offset_um - scenario.reference.amplitude_um;
  result.reference_max_um = scenario.reference.offset_um + scenario.reference.amplitude_um;
  result.controller_origin = controllers.origin;
  result.stage.preset = preset;
  result.stage.load_g = spec.load_g;
  result.stage.resonance_scale = spec.resonance_scale;
  result.stage.damping_factor = spec.damping_factor;
  result.stage.gain_compensation = calibration.gain_compensation;
  result.stage.zero_offset_um = calibration.zero_offset_m * 1e6;
  result.stage.resonance_hz =
      std::sqrt(physics.natural_frequency_squared()) / (2.0 * std::numbers::pi);
  result.stage.sigma1_v = scenario.actuator.sigma1_v;
  result.stage.sigma2_v = scenario.actuator.sigma2_v;
  result.stage.computation_delay = scenario.actuator.computation_delay;
  result.stage.interference = interference;

  if (q31) {
    run_format<Q31>(scenario, request, controllers, setup, calibration.zero_offset_m, result);
  } else {
    run_format<F32>(scenario, request, controllers, setup, calibration.zero_offset_m, result);
  }
  return result;
}

}  // namespace nanoservo::sim
