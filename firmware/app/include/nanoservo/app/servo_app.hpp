#pragma once
// ServoApp<Board, Format>: the per-tick body of the control ISR, composing the HAL board, the
// supervisor, the reference generator, the tracking controller (Fig. 3) and telemetry.
//
// on_tick(), once per control tick, in this order (cycle stamps between the stages, as moteus
// does, readable from last_cycles()/max_cycles() and as telemetry channels):
//   0. tick.begin_step(); DAC latch of the code written in the previous tick (LDAC at the tick
//      instant: a fixed one-sample computation delay, tools/design/README.md, "Computation delay"),
//      when LatchTiming::kNextTick;
//   1. encoder: read, wrap-safe count → position_counts → y (unit_conversion.hpp);
//   2. checks: supervisor.begin_sample (overrun, signal lost, jump, travel limits, arming);
//   3. reference: r = reference.next() (on the first tracking sample: rest := y, start ramp);
//   4. control: u_m = controller.step(r, y), code = dac_code(u_m), only while tracking; then
//      supervisor.check_controller (non-finite, Q31 saturation count). With a test signal
//      configured (ServoConfig::injection, off by default) the step is
//      controller.step(r, y, d), d = injection.next(): d is added ahead of the controller's
//      saturation (Figs. 13, 17, 18); the generator restarts on the first tracking sample and
//      advances only while tracking. Without it the step is the plain step(r, y);
//   5. output: supervisor.dac_code (tracking: the controller's code; otherwise the bounded ramp
//      to the safe code), dac.write, and dac.latch when LatchTiming::kEndOfStep; fault LED;
//   6. telemetry: record → SPSC ring (decimated: assembled only when kept; overflow
//      counted); tick.end_step().
// A fault detected in stage 2 or 4 never lets that sample's controller code reach the DAC.
//
// Identify mode (firmware/identify/README.md): arm_identification() arms the supervisor as arm()
// does (its limits and checks all apply), and while it tracks stage 4 is the stepped-sine
// excitation instead of the tracking step: open loop the excitation's code (bias + sine, no
// controller), closed loop the controller's step(r_hold, y, d) with the excitation as d and
// r_hold the position at the first tracking sample; either way the lock-in gets the tick's
// code and position. The run's main-loop half (identify_run.hpp) sequences it; leaving
// tracking (fault, disarm) ends the mode, the supervisor ramping the DAC as always.
//
// Between samples (main loop, never concurrently with on_tick): configure(), load_coefficients()
// (a bad blob latches kBadCoefficientBlob and keeps the previous coefficients), arm(), stop(),
// disarm(), clear_fault(), set_mode(); service_telemetry() is the ring's consumer and may run
// concurrently with on_tick (lock-free SPSC).
//
// Controller: TrackingController<Format> by default; any type with the same interface
// (configure, set_mode, reset, step, signals, saturation_count, nonfinite) works, which the
// fault-injection tests use. A test signal needs step(r, y, d) as well (else configure()
// refuses it with kBadInjection).
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <utility>

#include "nanoservo/app/board.hpp"
#include "nanoservo/app/unit_conversion.hpp"
#include "nanoservo/base/float_bits.hpp"
#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/control/signals.hpp"
#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/identify/excitation.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/reference/injection_generator.hpp"
#include "nanoservo/reference/reference_generator.hpp"
#include "nanoservo/supervisor/supervisor.hpp"
#include "nanoservo/telemetry/telemetry_channel.hpp"

namespace nanoservo::app {

enum class LatchTiming : std::uint8_t {
  kNextTick = 0,   // latch at the start of the next tick: deterministic update instant
  kEndOfStep = 1,  // latch right after the write: shortest delay, jitters with the step time
};

struct ServoConfig {
  float um_per_count = 0.0012F;  // 1.2 nm linear encoder
  std::int32_t zero_count = 0;   // encoder count at position 0
  float dac_full_scale_v = 10.0F;
  LatchTiming latch = LatchTiming::kNextTick;
  AntiwindupMode mode = AntiwindupMode::kRobust;
  bool rest_at_measured_position = true;  // the reference ramps from where the stage is
  supervisor::SupervisorConfig supervisor{};
  reference::ReferenceConfig reference{};
  // Test signal added ahead of the saturation; shape kOff (the default) injects nothing. Its
  // sample rate is the reference's, its Q31 full scale the controller's voltage full scale.
  reference::InjectionConfig injection{};
  telemetry::TelemetryConfig telemetry{};
};

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] AppStatus : std::uint8_t;
enum class AppStatus : std::uint8_t {
  kOk = 0,
  kNotIdle,             // configure only in idle
  kBadConversion,       // encoder or DAC parameters
  kBadSupervisor,       // SupervisorConfig rejected
  kBadReference,        // ReferenceConfig rejected
  kBlobRejected,        // the blob failed validation (see BlobResult); fault latched
  kFormatMissing,       // the blob has no controller for this build's numeric format; fault latched
  kControllerRejected,  // the controller refused the coefficients; fault latched
  kScalingChanged,      // Q31: a blob with another signal scaling while not idle; fault latched
  kBadInjection,        // InjectionConfig rejected, or the controller cannot take a test signal
  // The loop rate (ReferenceConfig::sample_rate_hz) is not the rate the coefficients were
  // designed for: a controller discretized at 20 kHz run at 10 kHz moves every pole and zero
  // (the internal model to half its frequency). From load_coefficients the fault latches.
  kSampleRateMismatch,
};

// Cycle-counter differences per stage of the last tick (wrap-safe).
struct StageCycles {
  std::uint32_t encoder = 0;
  std::uint32_t checks = 0;
  std::uint32_t reference = 0;
  std::uint32_t control = 0;
  std::uint32_t output = 0;
  std::uint32_t telemetry = 0;
  std::uint32_t total = 0;
};

template <app::ServoBoard Board, NumericFormat Format,
          class Controller = TrackingController<Format>, std::size_t TelemetryCapacity = 64>
class ServoApp {
 public:
  using Sample = typename Format::Sample;
  using Coefficients = ControllerCoefficients<typename numeric::FormatTraits<Format>::Section>;
  using Dac = std::remove_cvref_t<decltype(std::declval<Board&>().dac())>;
  static constexpr bool kQ31 = std::is_same_v<Format, Q31>;
  static constexpr std::uint32_t kDacMaxCode =
      static_cast<std::uint32_t>((std::uint64_t{1} << Dac::kBits) - 1U);

  explicit ServoApp(Board& board)
      : board_(board),
        telemetry_(kQ31 ? telemetry::NumericTag::kQ31 : telemetry::NumericTag::kF32) {}

  AppStatus configure(const ServoConfig& config) {
    if (supervisor_.state() != supervisor::State::kIdle) return AppStatus::kNotIdle;
    const ControllerScaling scaling = active_scaling();
    if (!conversion_.configure(config.um_per_count, config.dac_full_scale_v, kDacMaxCode,
                               scaling.position_full_scale_um, scaling.voltage_full_scale_v)) {
      return AppStatus::kBadConversion;
    }
    supervisor::SupervisorConfig sup = config.supervisor;
    sup.dac_max_code = kDacMaxCode;
    if (supervisor_.configure(sup) != supervisor::ConfigStatus::kOk) {
      return AppStatus::kBadSupervisor;
    }
    reference::ReferenceConfig ref = config.reference;
    ref.position_full_scale_um = scaling.position_full_scale_um;
    if (reference::ReferenceGenerator<Format>::check(ref) != reference::ReferenceStatus::kOk) {
      return AppStatus::kBadReference;
    }
    if (have_coefficients_ &&
        !same_sample_rate(config.reference.sample_rate_hz, accepted_.sample_rate_hz)) {
      return AppStatus::kSampleRateMismatch;
    }
    const reference::InjectionConfig injection = injection_config(config, scaling);
    if (reference::InjectionGenerator<Format>::check(injection) !=
            reference::InjectionStatus::kOk ||
        (injection.shape != reference::InjectionShape::kOff && !kControllerTakesInjection)) {
      return AppStatus::kBadInjection;
    }
    // Both statuses are kOk: configure() runs the check() that accepted each configuration
    // above, on the same values.
    static_cast<void>(reference_.configure(ref));
    static_cast<void>(injection_.configure(injection));
    telemetry_.configure(config.telemetry);
    controller_.set_mode(config.mode);
    config_ = config;
    return AppStatus::kOk;
  }

  // Between samples. Validates the blob completely (blob/README.md), then checks that it holds
  // a controller for this build's format that the controller and (Q31) the signal conversions
  // accept; only then does the controller get the new coefficients. Any failure latches
  // kBadCoefficientBlob and leaves the running coefficients untouched.
  AppStatus load_coefficients(std::span<const std::byte> bytes) {
    staging_ = blob::CoefficientSet{};
    last_blob_result_ = blob::decode_coefficient_blob(bytes, staging_);
    if (!last_blob_result_.ok()) return reject(AppStatus::kBlobRejected);
    if (!(kQ31 ? staging_.has_q31 : staging_.has_f32)) return reject(AppStatus::kFormatMissing);
    const Coefficients& coefficients = controller_coefficients(staging_);
    if (reference_.configured() &&
        !same_sample_rate(coefficients.sample_rate_hz, reference_.config().sample_rate_hz)) {
      return reject(AppStatus::kSampleRateMismatch);
    }
    const ControllerScaling before = active_scaling();
    const ControllerScaling& after = coefficients.scaling;
    const bool same_scaling = after.position_full_scale_um == before.position_full_scale_um &&
                              after.error_full_scale_um == before.error_full_scale_um &&
                              after.voltage_full_scale_v == before.voltage_full_scale_v;
    UnitConversion<Format> conversion = conversion_;
    reference::ReferenceConfig reference_config = reference_.config();
    reference::InjectionConfig injection_config = injection_.config();
    if (kQ31 && !same_scaling) {
      // Positions and voltages change meaning: only while idle, and only if everything that
      // depends on the scaling accepts it.
      if (supervisor_.state() != supervisor::State::kIdle) {
        return reject(AppStatus::kScalingChanged);
      }
      reference_config.position_full_scale_um = after.position_full_scale_um;
      injection_config.voltage_full_scale_v = after.voltage_full_scale_v;
      if (!conversion.configure(config_.um_per_count, config_.dac_full_scale_v, kDacMaxCode,
                                after.position_full_scale_um, after.voltage_full_scale_v) ||
          (reference_.configured() && reference::ReferenceGenerator<Format>::check(
                                          reference_config) != reference::ReferenceStatus::kOk) ||
          reference::InjectionGenerator<Format>::check(injection_config) !=
              reference::InjectionStatus::kOk) {
        return reject(AppStatus::kScalingChanged);
      }
    }
    if (controller_.configure(coefficients) != ConfigureStatus::kOk) {
      return reject(AppStatus::kControllerRejected);
    }
    accepted_ = coefficients;
    have_coefficients_ = true;
    ++coefficient_generation_;
    if (kQ31 && !same_scaling) {
      conversion_ = conversion;
      // kOk: both configurations passed check() with the new full scales above.
      if (reference_.configured()) static_cast<void>(reference_.configure(reference_config));
      static_cast<void>(injection_.configure(injection_config));
    }
    return AppStatus::kOk;
  }

  // Between samples. idle → arming; false if not idle or no coefficients are loaded.
  bool arm() { return supervisor_.arm(have_coefficients_); }
  // Between samples. idle → arming in identify mode; closed loop needs the coefficients (and a
  // controller that takes a test signal), open loop none. false if refused.
  bool arm_identification(bool closed_loop) {
    if (closed_loop && !(have_coefficients_ && kControllerTakesInjection)) return false;
    if (!supervisor_.arm(true)) return false;
    identify_ = true;
    identify_closed_ = closed_loop;
    return true;
  }
  bool identifying() const { return identify_; }
  bool tracking() const { return supervisor_.state() == supervisor::State::kTracking; }
  identify::Excitation<Format>& excitation() { return excitation_; }
  // The position of the last tick, in encoder counts from the zero position.
  std::int32_t last_position_counts() const { return last_counts_; }
  // Between samples: ramps the reference back to rest, then disarms (DAC to safe). While
  // arming there is nothing to ramp: disarms at once.
  void stop() {
    if (supervisor_.state() == supervisor::State::kArming) {
      disarm();
    } else if (supervisor_.state() == supervisor::State::kTracking) {
      stop_requested_ = true;
    }
  }
  // Between samples: disarms now; the DAC ramps to safe within the bound.
  void disarm() {
    supervisor_.disarm();
    reference_.halt();
    stop_requested_ = false;
    identify_ = false;
  }
  bool clear_fault() { return supervisor_.clear_fault(); }
  void set_mode(AntiwindupMode mode) {
    controller_.set_mode(mode);
    config_.mode = mode;
  }

  // The control ISR body.
  void on_tick() {
    auto& tick = board_.tick();
    auto& cycles = board_.cycles();
    tick.begin_step();
    const std::uint32_t t0 = cycles.now();
    if (config_.latch == LatchTiming::kNextTick) board_.dac().latch();

    // 1. encoder
    const app::EncoderSample sample = board_.encoder().read();
    const std::int32_t counts = position_counts(sample.count, config_.zero_count);
    const Sample y = conversion_.position(counts);
    const std::uint32_t t1 = cycles.now();

    // 2. checks
    const supervisor::TickPlan plan = supervisor_.begin_sample(
        {sample.count, counts, sample.signal_ok, static_cast<std::uint32_t>(tick.overrun_count())});
    if (!plan.run_controller && reference_.state() != reference::EnvelopeState::kStopped) {
      reference_.halt();  // fault or disarm: the supervisor ramps the DAC, not the reference
      stop_requested_ = false;
    }
    identify_ = identify_ && supervisor_.state() != supervisor::State::kIdle &&
                supervisor_.state() != supervisor::State::kFault;
    if (plan.entered_tracking) {
      controller_.reset();
      controller_.set_mode(config_.mode);
      if (config_.rest_at_measured_position) static_cast<void>(reference_.set_rest(y));
      if (identify_) {
        excitation_.begin(supervisor_.command());
        hold_r_ = y;
      } else {
        reference_.start();
      }
      injection_.restart();
    }
    const std::uint32_t t2 = cycles.now();

    // 3. reference
    if (stop_requested_ && plan.run_controller) {
      reference_.stop();
      if (reference_.state() == reference::EnvelopeState::kStopped) {
        supervisor_.disarm();
        stop_requested_ = false;
      }
    }
    const Sample r = reference_.next();
    const std::uint32_t t3 = cycles.now();

    // 4. control
    std::uint32_t code = 0;
    last_injection_ = Sample{};
    if (plan.run_controller) {
      if (identify_) {
        code = identify_step(y, counts);
      } else {
        const Sample u_m = controlled_step(r, y);
        bool nonfinite = controller_.nonfinite();
        if constexpr (!kQ31) nonfinite = nonfinite || !is_finite(u_m);
        code = conversion_.dac_code(u_m);
        supervisor_.check_controller({nonfinite, controller_.saturation_count()});
      }
    }
    last_counts_ = counts;
    const std::uint32_t t4 = cycles.now();

    // 5. output
    last_code_ = supervisor_.dac_code(code);
    board_.dac().write(last_code_);
    if (config_.latch == LatchTiming::kEndOfStep) board_.dac().latch();
    board_.fault_led().set(supervisor_.state() == supervisor::State::kFault);
    const std::uint32_t t5 = cycles.now();

    // 6. telemetry (the record carries this tick's stage cycles up to the output stage). It is
    // assembled only on the samples the decimation keeps.
    telemetry_.offer_filled([&](telemetry::Record& record) {
      record.sample_index = sample_index_;
      record.dac_code = last_code_;
      record.step_cycles = t5 - t0;
      record.state = static_cast<std::uint8_t>(supervisor_.state());
      record.fault = static_cast<std::uint8_t>(supervisor_.latched_fault());
      telemetry::capture_signals(controller_.signals(), record);
      record.channels[0] = telemetry::raw_bits(r);
      record.channels[1] = telemetry::raw_bits(y);
      record.channels[10] = t1 - t0;
      record.channels[11] = t2 - t1;
      record.channels[12] = t3 - t2;
      record.channels[13] = t4 - t3;
      record.channels[14] = t5 - t4;
      record.channels[15] = static_cast<std::uint32_t>(sample.count);
    });
    const std::uint32_t t6 = cycles.now();

    last_cycles_ = {t1 - t0, t2 - t1, t3 - t2, t4 - t3, t5 - t4, t6 - t5, t6 - t0};
    update_max(last_cycles_);
    ++sample_index_;
    tick.end_step();
  }

  // Main loop: frames queued telemetry records onto the board's byte sink.
  std::size_t service_telemetry(std::size_t max_frames = 8) {
    return telemetry_.service(board_.telemetry(), max_frames);
  }
  // Main loop: the same onto another sink. The link runtime (firmware/link) shares one port
  // between its responses and the telemetry frames, so it writes them itself.
  template <class Sink>
  std::size_t service_telemetry(Sink& sink, std::size_t max_frames) {
    return telemetry_.service(sink, max_frames);
  }

  const supervisor::Supervisor& supervisor() const { return supervisor_; }
  const Controller& controller() const { return controller_; }
  Controller& controller() { return controller_; }
  const reference::ReferenceGenerator<Format>& reference() const { return reference_; }
  const reference::InjectionGenerator<Format>& injection() const { return injection_; }
  // The test signal d added in the last tick (0 when off or not tracking).
  Sample last_injection() const { return last_injection_; }
  const telemetry::TelemetryChannel<TelemetryCapacity>& telemetry() const { return telemetry_; }
  // The coefficients the controller runs (valid only if coefficients_loaded()).
  const Coefficients& active_coefficients() const { return accepted_; }
  bool coefficients_loaded() const { return have_coefficients_; }
  std::uint32_t coefficient_generation() const { return coefficient_generation_; }
  std::uint32_t rejected_blobs() const { return rejected_blobs_; }
  const blob::BlobResult& last_blob_result() const { return last_blob_result_; }
  const StageCycles& last_cycles() const { return last_cycles_; }
  const StageCycles& max_cycles() const { return max_cycles_; }
  std::uint32_t sample_index() const { return sample_index_; }
  std::uint32_t last_dac_code() const { return last_code_; }
  const UnitConversion<Format>& conversion() const { return conversion_; }
  const ServoConfig& config() const { return config_; }
  // The blob decoded by the last load_coefficients(), accepted or not: the link reports the
  // design rate of a refused controller from it.
  const blob::CoefficientSet& staged_coefficients() const { return staging_; }
  Board& board() { return board_; }

 private:
  static const Coefficients& controller_coefficients(const blob::CoefficientSet& set) {
    if constexpr (kQ31) {
      return set.q31;
    } else {
      return set.f32;
    }
  }

  static constexpr bool kControllerTakesInjection = requires(Controller & c, Sample v) {
    c.step(v, v, v);
  };

  // The step of stage 4: the plain step unless a test signal is configured (a configuration
  // branch, the same every sample). Left to the compiler: forced inline into on_tick it cost 28
  // (F32) and 4 (Q31) instructions per sample more (callgrind, GCC 12), as did on_tick forced
  // inline into the loop that calls it (37 and 16).
  Sample controlled_step(Sample r, Sample y) {
    if constexpr (kControllerTakesInjection) {
      if (injection_.enabled()) {
        last_injection_ = injection_.next();
        return controller_.step(r, y, last_injection_);
      }
    }
    return controller_.step(r, y);
  }

  // Stage 4 in identify mode (arm_identification): the excitation's code, or the controller's
  // step with the excitation as its test signal.
  std::uint32_t identify_step(Sample y, std::int32_t counts) {
    if constexpr (kControllerTakesInjection) {
      if (identify_closed_) {
        const Sample u_m = controller_.step(hold_r_, y, excitation_.injection());
        bool nonfinite = controller_.nonfinite();
        if constexpr (!kQ31) nonfinite = nonfinite || !is_finite(u_m);
        const std::uint32_t code = conversion_.dac_code(u_m);
        supervisor_.check_controller({nonfinite, controller_.saturation_count()});
        excitation_.observe(code, counts);
        return code;
      }
    }
    return excitation_.open_loop_code(counts);
  }

  static reference::InjectionConfig injection_config(const ServoConfig& config,
                                                     const ControllerScaling& scaling) {
    reference::InjectionConfig injection = config.injection;
    injection.sample_rate_hz = config.reference.sample_rate_hz;
    injection.voltage_full_scale_v = scaling.voltage_full_scale_v;
    return injection;
  }

  AppStatus reject(AppStatus status) {
    supervisor_.report_bad_blob();
    ++rejected_blobs_;
    return status;
  }

  ControllerScaling active_scaling() const {
    return have_coefficients_ ? accepted_.scaling : ControllerScaling{};
  }

  void update_max(const StageCycles& c) {
    // A select, not a branch: this runs in the ISR, whose path must not depend on the data (a
    // branch that skips the store saved about one instruction per field on the host).
    auto raise = [](std::uint32_t& m, std::uint32_t v) { m = v > m ? v : m; };
    raise(max_cycles_.encoder, c.encoder);
    raise(max_cycles_.checks, c.checks);
    raise(max_cycles_.reference, c.reference);
    raise(max_cycles_.control, c.control);
    raise(max_cycles_.output, c.output);
    raise(max_cycles_.telemetry, c.telemetry);
    raise(max_cycles_.total, c.total);
  }

  Board& board_;
  ServoConfig config_{};
  UnitConversion<Format> conversion_{};
  supervisor::Supervisor supervisor_{};
  reference::ReferenceGenerator<Format> reference_{};
  reference::InjectionGenerator<Format> injection_{};
  Sample last_injection_{};
  identify::Excitation<Format> excitation_{};
  bool identify_ = false;         // armed by arm_identification, until it leaves tracking
  bool identify_closed_ = false;  // with the controller
  Sample hold_r_{};               // closed loop: the position held
  std::int32_t last_counts_ = 0;
  Controller controller_{};
  telemetry::TelemetryChannel<TelemetryCapacity> telemetry_;
  blob::CoefficientSet staging_{};  // decoded blob, before any check passed
  blob::BlobResult last_blob_result_{};
  Coefficients accepted_{};  // what the controller runs
  bool have_coefficients_ = false;
  std::uint32_t coefficient_generation_ = 0;
  std::uint32_t rejected_blobs_ = 0;
  bool stop_requested_ = false;
  std::uint32_t sample_index_ = 0;
  std::uint32_t last_code_ = 0;
  StageCycles last_cycles_{};
  StageCycles max_cycles_{};
};

}  // namespace nanoservo::app
