#include "run.hpp"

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
#include "nanoservo/closed_loop/closed_loop.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/sim/sim_board.hpp"
#include "nanoservo/supervisor/fault_codes.hpp"
#include "scan_metrics.hpp"
#include "scenario_loop.hpp"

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

// Signals of Fig. 3 in physical units (um, V) for the trace.
template <NumericFormat Format>
LoopSignals<double> physical(const LoopSignals<typename Format::Sample>& s,
                             const ControllerScaling& scaling) {
  const closed_loop::PhysicalScale k = closed_loop::physical_scale<Format>(scaling);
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

// Loads, configures and arms the app as every closed loop does (closed_loop::start_loop); a
// refusal is named by the scenario's file, table and key where the firmware's status allows.
template <NumericFormat Format, class App>
void start_servo(App& servo, const closed_loop::LoopInput& input, const Scenario& scenario,
                 const ControllerSet& set) {
  const closed_loop::StartResult started = closed_loop::start_loop(input, servo);
  const std::string status = std::to_string(static_cast<int>(started.status));
  switch (started.step) {
    case closed_loop::StartStep::kStarted:
      return;
    case closed_loop::StartStep::kLoadCoefficients:
      throw ScenarioError("controller " + set.origin + " (" + Format::kName +
                          ") rejected by ServoApp::load_coefficients: " +
                          blob::describe(servo.last_blob_result()) + ", status " + status);
    case closed_loop::StartStep::kConfigure:
      throw ScenarioError(scenario.source + ": " +
                          configure_failure<Format>(started.status,
                                                    closed_loop::servo_config(input),
                                                    servo.active_coefficients().scaling) +
                          " (ServoApp::configure, " + Format::kName + ")");
    case closed_loop::StartStep::kArm:
      break;
  }
  throw ScenarioError("ServoApp::arm refused");
}

// What `nanoservo sim` adds to each sample of the closed loop: the trace row, the supervisor's
// fault and the runner's divergence checks (|e| > 20 um after t0, the position outside
// [-10, 110] um), which end the run.
template <NumericFormat Format, class App>
class RunObserver {
 public:
  RunObserver(const RunRequest& request, const closed_loop::LoopInput& input, const SimBoard& board,
              const App& servo, double scan_fraction, RunResult& result)
      : request_(request),
        fs_(input.run.sample_rate_hz),
        first_(input.run.window_first),
        board_(board),
        servo_(servo),
        scaling_(servo.active_coefficients().scaling),
        injection_v_per_unit_(std::same_as<Format, Q31>
                                  ? static_cast<double>(scaling_.voltage_full_scale_v) /
                                        2147483648.0
                                  : 1.0),
        scan_(input.reference.waveform == reference::Waveform::kTriangle),
        scan_window_(input.run.window_first, input.run.window_last, scan_fraction),
        result_(result) {
    if (request.keep_trace) {
      result.trace.reserve(static_cast<std::size_t>(input.run.total_samples));
    }
  }

  // False ends the run after this sample.
  bool operator()(const closed_loop::LoopSample& s) {
    if (request_.keep_trace) record(s);
    if (scan_) {
      // The phase r was produced at: next() has advanced the generator by one increment since.
      const reference::PhaseAccumulator& phase = servo_.reference().phase();
      const auto phase32 = static_cast<std::uint32_t>((phase.phase() - phase.increment()) >> 32U);
      scan_window_.add(s.n, phase32, s.e_um);
    }
    track_model_gain(s.n);
    // Outside [min, max], infinite or NaN (every comparison with NaN is false): one test.
    const bool out_of_travel = !(s.y_true_um >= kTravelMinUm && s.y_true_um <= kTravelMaxUm);
    const bool error_too_large = s.n >= first_ && std::abs(s.e_um) > kDivergenceErrorUm;
    if (servo_.supervisor().state() == supervisor::State::kFault && result_.metrics.fault.empty()) {
      result_.metrics.fault =
          std::string(supervisor::to_string(servo_.supervisor().latched_fault())) +
          " at t = " + std::to_string(time_s(s.n)) + " s";
    }
    if (!out_of_travel && !error_too_large) return true;
    const bool stop = out_of_travel || request_.stop_at_error_limit;
    Metrics& m = result_.metrics;
    if (!m.diverged || stop) {  // the first crossing, and what ends the run
      const std::string reason =
          (out_of_travel ? "position " + std::to_string(s.y_true_um) + " um outside [-10, 110] um"
                         : "|e| = " + std::to_string(std::abs(s.e_um)) + " um > 20 um") +
          " at t = " + std::to_string(time_s(s.n)) + " s";
      m.divergence = m.diverged ? m.divergence + "; then " + reason : reason;
      m.diverged = true;
    }
    return !stop;
  }

  [[nodiscard]] bool scan() const { return scan_; }
  [[nodiscard]] ScanIndices scan_indices() const { return scan_window_.indices(); }

 private:
  [[nodiscard]] double time_s(std::int64_t n) const { return static_cast<double>(n) / fs_; }

  void track_model_gain(std::int64_t n) {
    Metrics& m = result_.metrics;
    const double g = static_cast<double>(servo_.controller().model_gain());
    m.model_gain_finite = m.model_gain_finite && std::isfinite(g);
    m.model_gain_end = g;
    if (n < first_) return;
    const bool first = n == first_;
    m.model_gain_window_min = first ? g : std::min(m.model_gain_window_min, g);
    m.model_gain_window_max = first ? g : std::max(m.model_gain_window_max, g);
  }

  void record(const closed_loop::LoopSample& s) {
    const LoopSignals<double> c = physical<Format>(servo_.controller().signals(), scaling_);
    const PlantSample& p = board_.plant().last();
    result_.trace.push_back(
        TraceRow{time_s(s.n), s.r_um, s.y_true_um, c.y, s.e_um, c.e, c.y_d, c.y_lin, c.u_lin, c.u_d,
                 c.u, c.u_m, c.u_tilde, p.drive_v, p.hysteresis_v,
                 static_cast<double>(servo_.last_injection()) * injection_v_per_unit_});
    if (servo_.controller().mode() == AntiwindupMode::kAdaptive) {
      result_.model_gain_trace.push_back(static_cast<double>(servo_.controller().model_gain()));
    }
  }

  const RunRequest& request_;
  double fs_;
  std::int64_t first_;
  const SimBoard& board_;
  const App& servo_;
  ControllerScaling scaling_;
  double injection_v_per_unit_;
  bool scan_;
  ScanAccumulator scan_window_;
  RunResult& result_;
};

// App: AnyLayoutApp<Format> or FixedLayoutApp<Format> (fixed_layout_app.hpp, run_format).
template <NumericFormat Format, class App>
void run_loop(const Scenario& scenario, const RunRequest& request, const ControllerSet& set,
              const ScenarioLoop& loop, RunResult& result) {
  const closed_loop::LoopInput& input = loop.input;
  SimBoard board(loop.plant_setup(), false, hal::kFirmwareUnderflow, closed_loop::dac_latch(input));
  auto application = std::make_unique<App>(board);
  App& servo = *application;
  start_servo<Format>(servo, input, scenario, set);
  RunObserver<Format, App> observer(request, input, board, servo, scenario.reference.scan_fraction,
                                    result);

  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  const closed_loop::LoopOutcome outcome =
      closed_loop::step_loop<Format>(input, board, servo, observer);
  const auto stop = std::chrono::steady_clock::now();
  Metrics& m = result.metrics;
  m.cpu_s = thread_cpu_seconds() - cpu_start;
  const std::int64_t n = outcome.samples;
  const double fs = input.run.sample_rate_hz;
  m.samples = n;
  m.simulated_s = static_cast<double>(n) / fs;
  m.wall_s = std::chrono::duration<double>(stop - start).count();
  m.ns_per_sample = n > 0 ? m.wall_s * 1e9 / static_cast<double>(n) : 0.0;
  write_window_metrics(outcome.window, fs, m);
  m.q31_saturations = servo.controller().saturation_count();
  m.nonfinite = servo.controller().nonfinite();
  if (observer.scan()) {
    const ScanIndices scan = observer.scan_indices();
    m.scan = true;
    m.scan_fraction = scenario.reference.scan_fraction;
    m.scan_e_m_nm = scan.e_m_nm;
    m.scan_l2_nm = scan.l2_nm;
    m.scan_samples = scan.samples;
  }
}

// The app built for the generated design's layout when the controller has exactly that shape
// (same results, fewer instructions: fixed_layout_app.hpp), the run-time cascades otherwise.
template <NumericFormat Format>
void run_format(const Scenario& scenario, const RunRequest& request, const ControllerSet& set,
                const ScenarioLoop& loop, RunResult& result) {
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
    run_loop<Format, FixedLayoutApp<Format>>(scenario, request, set, loop, result);
  } else {
    run_loop<Format, AnyLayoutApp<Format>>(scenario, request, set, loop, result);
  }
}

// The trace holds every sample in memory (TraceRow, 128 bytes): refuse a run whose trace
// cannot fit rather than fail in the middle of it.
void check_trace_fits(const Scenario& scenario, const RunRequest& request) {
  if (!request.keep_trace) return;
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

// What the run is, for its report: the case, the request and the stage as built.
RunResult describe_run(const Scenario& scenario, const CaseSpec& spec, const RunRequest& request,
                       const ControllerSet& controllers, const ScenarioLoop& loop) {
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
  StageInfo& stage = result.stage;
  stage.preset = loop.stage_preset;
  stage.load_g = spec.load_g;
  stage.resonance_scale = spec.resonance_scale;
  stage.damping_factor = spec.damping_factor;
  stage.gain_compensation = loop.calibration.gain_compensation;
  stage.zero_offset_um = loop.calibration.zero_offset_m * 1e6;
  stage.resonance_hz =
      std::sqrt(loop.physics.natural_frequency_squared()) / (2.0 * std::numbers::pi);
  stage.sigma1_v = scenario.actuator.sigma1_v;
  stage.sigma2_v = scenario.actuator.sigma2_v;
  stage.computation_delay = scenario.actuator.computation_delay;
  stage.interference = loop.interference;
  return result;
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
  check_request(scenario, request, controllers);
  check_trace_fits(scenario, request);
  const ScenarioLoop loop = describe_loop(scenario, spec, request, controllers);
  RunResult result = describe_run(scenario, spec, request, controllers, loop);
  if (loop.input.run.numeric == closed_loop::LoopNumeric::kQ31) {
    run_format<Q31>(scenario, request, controllers, loop, result);
  } else {
    run_format<F32>(scenario, request, controllers, loop, result);
  }
  return result;
}

}  // namespace nanoservo::sim
