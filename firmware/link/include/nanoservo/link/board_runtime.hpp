#pragma once
// BoardRuntime<App, Port, Store>: the main-loop service that lets a host operate a board over
// one byte stream (README.md is the protocol). It reads command frames from the port, executes
// them only through ServoApp's between-sample entry points (configure, load_coefficients, arm,
// stop, disarm, clear_fault), answers each with one response frame, and writes the app's
// telemetry frames onto the same port, never cutting a frame to insert another.
//
// Safety rules (README.md, "Safety"; each has a test, firmware.link.Runtime*):
//   - boot() leaves the board idle at the safe DAC code with the store's controller, if valid;
//   - nothing arms but an arm command, and arm needs a verified controller at the loop rate;
//   - an upload that is interrupted, too large or has a wrong CRC never reaches the app: the
//     previous controller stays active, the board idle;
//   - load and configure only while idle;
//   - the link watchdog disarms (the supervisor's bounded ramp to safe) when armed and no
//     valid command frame arrived for the configured time.
//
// Bounded work per service() call: at most kReadBytesPerService bytes read and decoded, at
// most one command executed, at most one response and kTelemetryFramesPerService telemetry
// frames written. The longest call is a load-commit: one blob validation (a CRC over at most
// kMaxBlobBytes) and one Store::save.
//
// Time is the control sample index (ServoApp::sample_index()), which the caller passes in, so
// the watchdog is deterministic in the simulator.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "nanoservo/app/board.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/identify/identify_run.hpp"
#include "nanoservo/link/build_id.hpp"
#include "nanoservo/link/command_decoder.hpp"
#include "nanoservo/link/config_mapping.hpp"
#include "nanoservo/link/controller_store.hpp"
#include "nanoservo/link/frame_codec.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/link/upload.hpp"

namespace nanoservo::link {

struct BootReport {
  app::AppStatus configure = app::AppStatus::kOk;  // of the board's configuration
  BootLoad load = BootLoad::kNoRecord;
  app::AppStatus load_status = app::AppStatus::kOk;
  blob::BlobError blob_error = blob::BlobError::kOk;
};

template <class App, app::LinkPort Port, ControllerStore Store>
class BoardRuntime {
  static_assert(Store::kMaxRecordBytes >= kMaxRecordBytes, "the store must hold a full record");

 public:
  static constexpr std::size_t kReadBytesPerService = 64;
  static constexpr std::size_t kTelemetryFramesPerService = 4;

  BoardRuntime(App& app, Port& port, Store& store, std::string_view firmware_id = "nanoservo")
      : app_(app), port_(port), store_(store) {
    firmware_id_.assign(firmware_id);
  }

  // Once, before the first service(): configures the app with the board's configuration and
  // loads the stored controller. A stored blob the app refuses latches kBadCoefficientBlob in
  // ServoApp; boot clears it again (the DAC is at the safe code, nothing ran), so the board
  // boots idle without a controller and status reports why (boot_load, boot_blob_error).
  BootReport boot(const app::ServoConfig& board_config) {
    boot_.configure = app_.configure(board_config);
    set_watchdog(kDefaultWatchdogMs);
    std::size_t n = store_.load_latest(upload_.record());
    n = n < upload_.record().size() ? n : upload_.record().size();
    if (n == 0) return boot_;
    const RecordView view = read_record(upload_.record().first(n));
    if (!view.ok) {
      boot_.load = BootLoad::kRecordUnreadable;
      return boot_;
    }
    boot_.load_status = app_.load_coefficients(view.blob);
    boot_.blob_error = app_.last_blob_result().error;
    if (boot_.load_status != app::AppStatus::kOk) {
      boot_.load = BootLoad::kRejected;
      static_cast<void>(app_.clear_fault());
      return boot_;
    }
    boot_.load = BootLoad::kLoaded;
    active_name_ = view.name;
    active_crc_ = crc32(view.blob);
    return boot_;
  }

  // Main loop. `now` = ServoApp::sample_index() (control samples since boot).
  void service(std::uint32_t now) {
    identify_.service(app_);  // the identify mode's main-loop half (README.md, "Identification")
    if (flush_response() && finish_telemetry_frame()) {
      receive(now);
      if (flush_response()) {
        static_cast<void>(app_.service_telemetry(telemetry_gate_, kTelemetryFramesPerService));
      }
    }
    check_watchdog(now);
  }

  const LinkCounters& counters() const { return decoder_.counters(); }
  const BootReport& boot_report() const { return boot_; }
  std::uint32_t watchdog_trips() const { return watchdog_trips_; }
  std::uint32_t watchdog_ms() const { return watchdog_ms_; }
  std::uint32_t uploads_abandoned() const { return upload_.abandoned(); }
  bool upload_active() const { return upload_.active(); }
  std::uint32_t upload_received() const { return upload_.received(); }
  const Name& controller_name() const { return active_name_; }
  std::uint32_t controller_crc() const { return active_crc_; }

 private:
  // The telemetry frames go through this gate, which tells from the bytes themselves whether
  // the stream stands between frames: every frame ends with its only 0x00.
  struct TelemetryGate {
    Port* port;
    bool mid_frame = false;
    std::size_t write(std::span<const std::byte> bytes) {
      const std::size_t n = static_cast<std::size_t>(port->write(bytes));
      if (n > 0 && n <= bytes.size()) mid_frame = bytes[n - 1] != std::byte{0};
      return n;
    }
  };

  // A response in the making: header fields and payload.
  struct Reply {
    Status status = Status::kOk;
    Reason reason = Reason::kNone;
    std::array<std::byte, kMaxPayloadBytes> buffer{};
    std::size_t size = 0;
  };

  // true once the response is completely on the port.
  bool flush_response() {
    while (tx_offset_ < tx_size_) {
      const std::span<const std::byte> rest(tx_.data() + tx_offset_, tx_size_ - tx_offset_);
      const std::size_t n = static_cast<std::size_t>(port_.write(rest));
      if (n == 0) return false;
      tx_offset_ += n < rest.size() ? n : rest.size();
    }
    return true;
  }

  // true once no telemetry frame is half written (max_frames 0: only the started one).
  bool finish_telemetry_frame() {
    if (telemetry_gate_.mid_frame) static_cast<void>(app_.service_telemetry(telemetry_gate_, 0));
    return !telemetry_gate_.mid_frame;
  }

  void receive(std::uint32_t now) {
    if (rx_offset_ == rx_size_) {
      rx_size_ = static_cast<std::size_t>(port_.read(rx_));
      rx_size_ = rx_size_ < rx_.size() ? rx_size_ : rx_.size();
      rx_offset_ = 0;
    }
    while (rx_offset_ < rx_size_) {
      const Received received = decoder_.feed(rx_[rx_offset_++]);
      if (received == Received::kNothing) continue;
      const CommandHeader& header = decoder_.command().header;
      Reply reply;
      if (received == Received::kVersionMismatch) {
        reply = message(Status::kVersionMismatch, Reason::kVersionMismatch, VersionInfo{});
      } else {
        last_valid_frame_ = now;
        execute(header.command, decoder_.command().payload, reply);
      }
      queue_response(header, reply);
      return;  // one command per call
    }
  }

  void queue_response(const CommandHeader& command, const Reply& reply) {
    const ResponseHeader header{command.sequence, command.command, reply.status, reply.reason};
    tx_size_ =
        encode_response(header, std::span<const std::byte>(reply.buffer.data(), reply.size), tx_);
    tx_offset_ = 0;
  }

  void check_watchdog(std::uint32_t now) {
    const supervisor::State state = app_.supervisor().state();
    if (watchdog_ticks_ == 0 ||
        (state != supervisor::State::kArming && state != supervisor::State::kTracking)) {
      return;
    }
    if (now - last_valid_frame_ < watchdog_ticks_) return;
    app_.disarm();  // the supervisor's bounded ramp to safe (README.md, "Watchdog")
    ++watchdog_trips_;
  }

  void set_watchdog(std::uint32_t ms) {
    watchdog_ms_ = ms;
    const auto rate = static_cast<std::uint64_t>(app_.config().reference.sample_rate_hz);
    watchdog_ticks_ = static_cast<std::uint32_t>((std::uint64_t{ms} * rate + 999U) / 1000U);
  }

  template <class Message>
  static Reply message(Status status, Reason reason, const Message& m) {
    Reply reply;
    reply.status = status;
    reply.reason = reason;
    reply.size = encode_message(m, reply.buffer).size();
    return reply;
  }
  template <class Message>
  static Reply ok(const Message& m) {
    return message(Status::kOk, Reason::kNone, m);
  }
  static Reply ok() { return Reply{}; }
  static Reply refuse(Reason reason, Refusal detail = {}) {
    return message(Status::kRefused, reason, detail);
  }
  static Reply bad_request(Reason reason, Refusal detail = {}) {
    return message(Status::kBadRequest, reason, detail);
  }
  static Reply bad_length(std::size_t got, std::size_t expected) {
    return bad_request(Reason::kBadPayloadLength, {0, 0, static_cast<std::uint32_t>(got),
                                                   static_cast<std::uint32_t>(expected)});
  }

  void execute(std::uint8_t id, std::span<const std::byte> payload, Reply& reply) {
    switch (static_cast<CommandId>(id)) {
      case CommandId::kHello:
        reply = payload.empty() ? ok(hello()) : bad_length(payload.size(), 0);
        return;
      case CommandId::kStatus:
        reply = payload.empty() ? ok(status()) : bad_length(payload.size(), 0);
        return;
      case CommandId::kConfigure:
        reply = configure(payload);
        return;
      case CommandId::kTelemetry:
        reply = telemetry(payload);
        return;
      case CommandId::kLoadBegin:
        reply = load_begin(payload);
        return;
      case CommandId::kLoadChunk:
        reply = load_chunk(payload);
        return;
      case CommandId::kLoadCommit:
        reply = payload.empty() ? load_commit() : bad_length(payload.size(), 0);
        return;
      case CommandId::kIdentifyPlan:
        reply = identify_plan(payload);
        return;
      case CommandId::kIdentifyFrequencies:
        reply = identify_frequencies(payload);
        return;
      case CommandId::kIdentifyStart:
        reply = payload.empty() ? identify_start() : bad_length(payload.size(), 0);
        return;
      case CommandId::kIdentifyRead:
        reply = identify_read(payload);
        return;
      default:
        reply = execute_state_command(id, payload);
        return;
    }
  }

  Reply execute_state_command(std::uint8_t id, std::span<const std::byte> payload) {
    const auto command = static_cast<CommandId>(id);
    const bool known = command == CommandId::kArm || command == CommandId::kStop ||
                       command == CommandId::kDisarm || command == CommandId::kClearFault;
    if (!known) return bad_request(Reason::kUnknownCommand, {0, 0, id, 0});
    if (!payload.empty()) return bad_length(payload.size(), 0);
    switch (command) {
      case CommandId::kArm:
        return arm();
      case CommandId::kStop:
        app_.stop();
        return ok();
      case CommandId::kDisarm:
        app_.disarm();
        return ok();
      default:
        return clear_fault();
    }
  }

  HelloInfo hello() const {
    HelloInfo h;
    h.numeric = App::kQ31 ? 1 : 0;
    h.loop_rate_hz = loop_rate_hz();
    h.controller_loaded = app_.coefficients_loaded() ? 1 : 0;
    h.controller_crc = active_crc_;
    h.controller_name = active_name_;
    h.firmware_id = firmware_id_;
    h.build_hash.assign(kBuildHash);
    return h;
  }

  StatusInfo status() {
    const supervisor::Supervisor& sup = app_.supervisor();
    StatusInfo s;
    s.state = static_cast<std::uint8_t>(sup.state());
    s.latched_fault = static_cast<std::uint8_t>(sup.latched_fault());
    s.fault_mask = sup.fault_mask();
    s.boot_load = static_cast<std::uint8_t>(boot_.load);
    s.boot_app_status = static_cast<std::uint8_t>(boot_.load_status);
    s.boot_blob_error = static_cast<std::uint8_t>(boot_.blob_error);
    s.upload_active = upload_.active() ? 1 : 0;
    s.upload_received = upload_.received();
    s.sample_index = app_.sample_index();
    s.link = decoder_.counters();
    s.overruns = static_cast<std::uint32_t>(app_.board().tick().overrun_count());
    s.telemetry_overflows = app_.telemetry().overflow_count();
    s.telemetry_frames = app_.telemetry().frames_sent();
    s.rejected_blobs = app_.rejected_blobs();
    s.coefficient_generation = app_.coefficient_generation();
    s.uploads_abandoned = upload_.abandoned();
    s.watchdog_trips = watchdog_trips_;
    s.watchdog_ms = watchdog_ms_;
    s.fault_count = sup.fault_count();
    const app::StageCycles& m = app_.max_cycles();
    s.max_cycles.cycles = {m.encoder, m.checks,    m.reference, m.control,
                           m.output,  m.telemetry, m.total};
    return s;
  }

  Reply not_idle() const {
    return refuse(Reason::kNotIdle,
                  {0, 0, static_cast<std::uint32_t>(app_.supervisor().state()), 0});
  }
  bool idle() const { return app_.supervisor().state() == supervisor::State::kIdle; }

  // ServoApp::configure reconfigures the supervisor, which sets the output to the safe code at
  // once: only when it is there already, or a disarm's ramp would end in a step.
  Reply refuse_unless_settled() const {
    if (!idle()) return not_idle();
    const supervisor::Supervisor& sup = app_.supervisor();
    if (sup.command() != sup.config().safe_dac_code) {
      return refuse(Reason::kStillRamping, {0, 0, sup.command(), sup.config().safe_dac_code});
    }
    return ok();
  }

  // An AppStatus other than kOk as a refusal, with the numbers that explain it.
  Reply refuse_app(app::AppStatus status) const {
    Refusal detail{static_cast<std::uint8_t>(status), 0, 0, 0};
    if (status == app::AppStatus::kBlobRejected) {
      detail.blob_error = static_cast<std::uint8_t>(app_.last_blob_result().error);
      detail.a = static_cast<std::uint32_t>(app_.last_blob_result().where.offset);
    } else if (status == app::AppStatus::kSampleRateMismatch) {
      const blob::CoefficientSet& staged = app_.staged_coefficients();
      detail.a = std::bit_cast<std::uint32_t>(App::kQ31 ? staged.q31.sample_rate_hz
                                                        : staged.f32.sample_rate_hz);
      detail.b = std::bit_cast<std::uint32_t>(loop_rate_hz());
    } else if (status == app::AppStatus::kNotIdle) {
      return not_idle();
    }
    return refuse(reason_for(status), detail);
  }

  Reply configure(std::span<const std::byte> payload) {
    ConfigureRequest request;
    if (!decode_message(payload, request))
      return bad_length(payload.size(), kConfigureRequestBytes);
    const FieldCheck check = check_fields(request);
    if (!check.ok) return bad_request(Reason::kBadField, {0, 0, check.field, 0});
    if (const Reply settled = refuse_unless_settled(); settled.status != Status::kOk) {
      return settled;
    }
    const app::AppStatus status = app_.configure(apply_request(request, app_.config()));
    if (status != app::AppStatus::kOk) return refuse_app(status);
    set_watchdog(request.watchdog_ms);
    return ok();
  }

  Reply telemetry(std::span<const std::byte> payload) {
    TelemetryRequest request;
    if (!decode_message(payload, request)) return bad_length(payload.size(), 7);
    if (request.decimation == 0) return bad_request(Reason::kBadField, {0, 0, 2, 0});
    if (request.enabled > 1) return bad_request(Reason::kBadField, {0, 0, 6, 0});
    if (const Reply settled = refuse_unless_settled(); settled.status != Status::kOk) {
      return settled;
    }
    app::ServoConfig config = app_.config();
    config.telemetry = {request.channel_mask, request.decimation, request.enabled != 0};
    const app::AppStatus status = app_.configure(config);
    return status == app::AppStatus::kOk ? ok() : refuse_app(status);
  }

  Reply load_begin(std::span<const std::byte> payload) {
    LoadBeginRequest request;
    if (!decode_message(payload, request)) return bad_length(payload.size(), 9);
    upload_.abandon();  // a new begin ends any upload in progress
    if (!request.name.printable()) return bad_request(Reason::kBadName);
    if (request.total_bytes == 0) return bad_request(Reason::kBadField, {0, 0, 0, 0});
    if (request.total_bytes > kMaxBlobBytes) {
      return refuse(Reason::kUploadTooLarge,
                    {0, 0, request.total_bytes, static_cast<std::uint32_t>(kMaxBlobBytes)});
    }
    if (!idle()) return not_idle();
    upload_.begin(request);
    return ok();
  }

  Reply load_chunk(std::span<const std::byte> payload) {
    LoadChunk chunk;
    if (!decode_chunk(payload, chunk)) return bad_length(payload.size(), 5);
    if (!upload_.active()) return refuse(Reason::kNoUpload);
    const UploadStep step = upload_.append(chunk);
    if (step.reason != Reason::kNone) return refuse(step.reason, {0, 0, step.a, step.b});
    return ok(ChunkAck{upload_.received()});
  }

  Reply load_commit() {
    if (!upload_.active()) return refuse(Reason::kNoUpload);
    if (!idle()) {
      upload_.abandon();
      return not_idle();
    }
    const UploadStep step = upload_.finish();
    if (step.reason != Reason::kNone) return refuse(step.reason, {0, 0, step.a, step.b});
    const app::AppStatus status = app_.load_coefficients(upload_.blob());
    if (status != app::AppStatus::kOk) return refuse_app(status);
    active_name_ = upload_.name();
    active_crc_ = upload_.crc();
    CommitInfo info{active_crc_, app_.coefficient_generation(), 0};
    info.saved = store_.save(upload_.seal_record()) ? 1 : 0;
    return ok(info);
  }

  Reply arm() {
    if (!idle()) return not_idle();
    if (!app_.coefficients_loaded()) return refuse(Reason::kNoController);
    const float design_rate = app_.active_coefficients().sample_rate_hz;
    if (!same_sample_rate(design_rate, loop_rate_hz())) {
      return refuse(Reason::kSampleRateMismatch, {0, 0, std::bit_cast<std::uint32_t>(design_rate),
                                                  std::bit_cast<std::uint32_t>(loop_rate_hz())});
    }
    return app_.arm() ? ok() : not_idle();
  }

  Reply clear_fault() {
    const supervisor::Supervisor& sup = app_.supervisor();
    if (sup.state() != supervisor::State::kFault) return refuse(Reason::kNoFault);
    if (!app_.clear_fault()) {
      return refuse(Reason::kStillRamping, {0, 0, sup.command(), sup.config().safe_dac_code});
    }
    return ok();
  }

  float loop_rate_hz() const { return app_.config().reference.sample_rate_hz; }
  double fs() const { return static_cast<double>(loop_rate_hz()); }

  static Reply bad_plan(identify::PlanError error, std::uint32_t b = 0) {
    return refuse(Reason::kBadPlan, {0, 0, static_cast<std::uint32_t>(error), b});
  }

  Reply identify_plan(std::span<const std::byte> payload) {
    IdentifyPlanRequest request;
    if (!decode_message(payload, request)) return bad_length(payload.size(), kIdentifyPlanBytes);
    if (identify_.active()) return not_idle();
    plan_ = identify::Plan{};
    const identify::PlanError error = identify::check_header(request.header, fs());
    if (error != identify::PlanError::kOk) return bad_plan(error);
    plan_.header = request.header;
    return ok();
  }

  Reply identify_frequencies(std::span<const std::byte> payload) {
    IdentifyFrequencies f;
    if (!decode_message(payload, f)) return bad_length(payload.size(), 5);
    if (identify_.active()) return not_idle();
    if (f.first != plan_.received || f.first + f.count > plan_.header.points) {
      return bad_plan(identify::PlanError::kIncomplete, plan_.received);
    }
    for (std::size_t i = 0; i < f.count; ++i) plan_.frequency_hz[f.first + i] = f.hz[i];
    plan_.received += f.count;
    return ok();
  }

  // What the envelope check needs: where the stage is, its travel and drive range (the DAC's
  // open loop, the controller's σ1 … σ2 closed loop).
  identify::Envelope envelope() const {
    const double um = static_cast<double>(app_.config().um_per_count);
    const double volts_per_code =
        static_cast<double>(app_.config().dac_full_scale_v) / App::kDacMaxCode;
    const supervisor::SupervisorConfig& s = app_.supervisor().config();
    identify::Envelope e;
    e.position_um = app_.last_position_counts() * um;
    e.drive_v = app_.supervisor().command() * volts_per_code;
    e.travel_min_um = s.travel_min_counts * um;
    e.travel_max_um = s.travel_max_counts * um;
    e.drive_max_v = App::kDacMaxCode * volts_per_code;
    if (plan_.header.closed_loop != 0) {
      e.drive_min_v = static_cast<double>(app_.active_coefficients().sigma1_v);
      e.drive_max_v = static_cast<double>(app_.active_coefficients().sigma2_v);
    }
    return e;
  }

  Reply identify_start() {
    if (const Reply settled = refuse_unless_settled(); settled.status != Status::kOk) {
      return settled;
    }
    if (plan_.header.points == 0) return bad_plan(identify::PlanError::kIncomplete);
    const identify::PlanError error = identify::check_frequencies(plan_, fs());
    if (error != identify::PlanError::kOk) return bad_plan(error, plan_.received);
    const bool closed = plan_.header.closed_loop != 0;
    if (closed && !app_.coefficients_loaded()) return refuse(Reason::kNoController);
    const identify::EnvelopeCheck check = identify::check_envelope(plan_.header, envelope());
    if (check.error != identify::PlanError::kOk) {
      return refuse(check.error == identify::PlanError::kDacRange ? Reason::kDriveRange
                                                                  : Reason::kTravelRange,
                    {0, 0, std::bit_cast<std::uint32_t>(check.value),
                     std::bit_cast<std::uint32_t>(check.bound)});
    }
    if (!app_.arm_identification(closed)) return not_idle();
    const app::ServoConfig& c = app_.config();
    const identify::BoardScales board{
        fs(),
        static_cast<double>(c.dac_full_scale_v),
        App::kDacMaxCode,
        static_cast<double>(c.um_per_count),
        app_.supervisor().config().safe_dac_code,
        static_cast<double>(app_.active_coefficients().scaling.voltage_full_scale_v)};
    identify_.start(plan_, identify::run_scales(plan_.header, board));
    const std::uint64_t samples = identify::plan_samples(plan_, fs());
    return ok(IdentifyStartInfo{static_cast<std::uint32_t>(samples),
                                static_cast<std::uint16_t>(identify_.segments())});
  }

  Reply identify_read(std::span<const std::byte> payload) {
    IdentifyReadRequest q;
    if (!decode_message(payload, q)) return bad_length(payload.size(), 2);
    if (q.index < identify_.results()) return ok(IdentifyPoint{identify_.result(q.index)});
    if (q.index >= identify_.segments()) return bad_request(Reason::kBadField, {0, 0, 0, 0});
    if (identify_.active()) {
      return refuse(Reason::kNotMeasured,
                    {0, 0, identify_.results(), static_cast<std::uint32_t>(identify_.state())});
    }
    const auto fault = static_cast<std::uint32_t>(app_.supervisor().latched_fault());
    return refuse(Reason::kRunAborted,
                  {0, 0, identify_.point_reached(),
                   fault | (static_cast<std::uint32_t>(identify_.cause()) << 8U)});
  }

  App& app_;
  Port& port_;
  Store& store_;
  CommandDecoder decoder_{};
  Upload upload_{};
  BootReport boot_{};
  Name active_name_{};
  std::uint32_t active_crc_ = 0;
  Text<32> firmware_id_{};
  std::array<std::byte, kReadBytesPerService> rx_{};
  std::size_t rx_size_ = 0;
  std::size_t rx_offset_ = 0;
  std::array<std::byte, kMaxResponseLineBytes> tx_{};
  std::size_t tx_size_ = 0;
  std::size_t tx_offset_ = 0;
  TelemetryGate telemetry_gate_{&port_};
  std::uint32_t last_valid_frame_ = 0;
  std::uint32_t watchdog_ms_ = 0;
  std::uint32_t watchdog_ticks_ = 0;
  std::uint32_t watchdog_trips_ = 0;
  identify::Plan plan_{};  // as loaded by identify-plan and identify-frequencies
  identify::IdentifyRun<App> identify_{};
};

}  // namespace nanoservo::link
