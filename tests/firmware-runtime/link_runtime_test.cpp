// The board runtime's safety rules (firmware/link/README.md, "Safety"), one test each, and its
// answers: every refusal with its reason, sequence echo, bad frames counted and not executed,
// and responses and telemetry sharing one port without a cut frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "link_runtime_bench.hpp"
#include "nanoservo/link/describe_response.hpp"

namespace {

using namespace nanoservo;
using link::CommandId;
using link::Reason;
using link::Status;
using supervisor::State;
using test::LinkBench;

link::HelloInfo hello_of(LinkBench& bench) {
  link::HelloInfo hello;
  EXPECT_TRUE(link::decode_message(bench.host->send(CommandId::kHello).payload(), hello));
  return hello;
}

void expect_refused(const link::Response& r, Status status, Reason reason) {
  EXPECT_EQ(r.header.status, status) << link::describe(r);
  EXPECT_EQ(r.header.reason, reason) << link::describe(r);
}

TEST(LinkRuntime, BootsIdleAtTheSafeCodeAndNeverArmsByItself) {
  LinkBench bench;
  EXPECT_EQ(bench.boot.configure, app::AppStatus::kOk);
  EXPECT_EQ(bench.boot.load, link::BootLoad::kNoRecord);
  bench.tick(4000);  // 200 ms without a command
  EXPECT_EQ(bench.state(), State::kIdle);
  EXPECT_TRUE(std::all_of(bench.board.dac_.writes.begin(), bench.board.dac_.writes.end(),
                          [](std::uint32_t code) { return code == test::kSafeCode; }));
  const link::HelloInfo hello = hello_of(bench);
  EXPECT_EQ(hello.controller_loaded, 0);
  EXPECT_EQ(hello.numeric, 0);
  EXPECT_EQ(hello.loop_rate_hz, 20000.0F);
  EXPECT_EQ(hello.firmware_id.view(), "nanoservo test board");
  EXPECT_EQ(hello.build_hash.view(), "unknown");
}

TEST(LinkRuntime, BootLoadsTheStoredControllerIdle) {
  const std::vector<std::byte> blob = test::link_blob();
  LinkBench bench({test::stored_record(blob, "stored-50hz")});
  EXPECT_EQ(bench.boot.load, link::BootLoad::kLoaded);
  bench.tick(1000);
  EXPECT_EQ(bench.state(), State::kIdle);
  EXPECT_EQ(bench.dac(), test::kSafeCode);
  const link::HelloInfo hello = hello_of(bench);
  EXPECT_EQ(hello.controller_loaded, 1);
  EXPECT_EQ(hello.controller_name.view(), "stored-50hz");
  EXPECT_EQ(hello.controller_crc, crc32(blob));
}

TEST(LinkRuntime, BootWithABadStoredRecordHasNoControllerAndStaysIdle) {
  std::vector<std::byte> blob = test::link_blob();
  blob[40] ^= std::byte{0x10};  // the blob's own CRC now fails
  LinkBench rejected({test::stored_record(blob, "damaged")});
  EXPECT_EQ(rejected.boot.load, link::BootLoad::kRejected);
  EXPECT_EQ(rejected.boot.blob_error, blob::BlobError::kBadCrc);
  EXPECT_EQ(rejected.state(), State::kIdle);
  EXPECT_FALSE(rejected.app->coefficients_loaded());
  const link::StatusInfo status = rejected.host->status();
  EXPECT_EQ(status.boot_load, static_cast<std::uint8_t>(link::BootLoad::kRejected));
  EXPECT_EQ(status.boot_blob_error, static_cast<std::uint8_t>(blob::BlobError::kBadCrc));

  std::vector<std::byte> record = test::stored_record(test::link_blob(), "x");
  record[0] = std::byte{9};  // another record version
  LinkBench unreadable({record});
  EXPECT_EQ(unreadable.boot.load, link::BootLoad::kRecordUnreadable);
  EXPECT_FALSE(unreadable.app->coefficients_loaded());
}

TEST(LinkRuntime, ArmIsRefusedWithoutAController) {
  LinkBench bench;
  expect_refused(bench.host->send(CommandId::kArm), Status::kRefused, Reason::kNoController);
  bench.tick(100);
  EXPECT_EQ(bench.state(), State::kIdle);
  EXPECT_EQ(link::describe(bench.host->send(CommandId::kArm)), "refused: no verified controller");
}

TEST(LinkRuntime, ArmWithAControllerTracks) {
  LinkBench bench;
  bench.track();
  bench.tick(10);
  EXPECT_EQ(bench.dac(), test::kCodeAt4V);
}

TEST(LinkRuntime, LoadWhileArmedOrTrackingIsRefused) {
  LinkBench bench;
  const std::vector<std::byte> blob = test::link_blob();
  bench.load(blob, "first");
  const std::uint32_t generation = bench.app->coefficient_generation();
  // Begun while idle, committed after arming: refused at the commit.
  ASSERT_EQ(
      bench.host->send(CommandId::kLoadBegin, test::begin_request(blob, "second")).header.status,
      Status::kOk);
  ASSERT_EQ(bench.host->send_chunks(blob).header.status, Status::kOk);
  ASSERT_EQ(bench.host->send(CommandId::kArm).header.status, Status::kOk);
  expect_refused(bench.host->send(CommandId::kLoadCommit), Status::kRefused, Reason::kNotIdle);
  bench.tick(test::kArmingSamples + 1);
  ASSERT_EQ(bench.state(), State::kTracking);
  const link::Response begin =
      bench.host->send(CommandId::kLoadBegin, test::begin_request(blob, "third"));
  expect_refused(begin, Status::kRefused, Reason::kNotIdle);
  EXPECT_EQ(link::describe(begin), "refused: not idle (state tracking)");
  EXPECT_EQ(bench.app->coefficient_generation(), generation);
  EXPECT_EQ(bench.runtime->controller_name().view(), "first");
  EXPECT_EQ(bench.state(), State::kTracking);
}

// Each way an upload can end early: the controller before it stays active, the board idle
// and without a fault, and nothing is saved.
TEST(LinkRuntime, InterruptedUploadKeepsThePreviousController) {
  LinkBench bench;
  const std::vector<std::byte> blob = test::link_blob();
  bench.load(blob, "previous");
  const std::uint32_t generation = bench.app->coefficient_generation();
  const std::span<const std::byte> half = std::span<const std::byte>(blob).first(blob.size() / 2);
  test::LinkHost& host = *bench.host;
  auto begin = [&](const char* name) {
    ASSERT_EQ(host.send(CommandId::kLoadBegin, test::begin_request(blob, name)).header.status,
              Status::kOk);
  };

  begin("no-commit");  // no commit: begins again below, which abandons it
  ASSERT_EQ(host.send(CommandId::kLoadChunk, test::chunk_payload(0, half)).header.status,
            Status::kOk);
  begin("new-begin");  // a new begin: the half upload is gone, this one is incomplete
  expect_refused(host.send(CommandId::kLoadCommit), Status::kRefused, Reason::kUploadIncomplete);

  begin("gap");
  const link::Response gap = host.send(CommandId::kLoadChunk, test::chunk_payload(10, half));
  expect_refused(gap, Status::kRefused, Reason::kUploadGap);
  EXPECT_EQ(link::describe(gap), "refused: chunk at offset 10, expected offset 0");
  expect_refused(host.send(CommandId::kLoadCommit), Status::kRefused, Reason::kNoUpload);

  link::LoadBeginRequest wrong_crc = test::begin_request(blob, "crc");
  wrong_crc.blob_crc ^= 1U;
  ASSERT_EQ(host.send(CommandId::kLoadBegin, wrong_crc).header.status, Status::kOk);
  ASSERT_EQ(host.send_chunks(blob).header.status, Status::kOk);
  expect_refused(host.send(CommandId::kLoadCommit), Status::kRefused, Reason::kUploadCrcMismatch);

  link::LoadBeginRequest too_large = test::begin_request(blob, "large");
  too_large.total_bytes = static_cast<std::uint32_t>(blob::kMaxBlobBytes + 1);
  const link::Response large = host.send(CommandId::kLoadBegin, too_large);
  expect_refused(large, Status::kRefused, Reason::kUploadTooLarge);
  EXPECT_EQ(link::describe(large), "refused: blob of 3903 bytes exceeds the limit of 3902 bytes");
  begin("overrun");
  ASSERT_EQ(host.send(CommandId::kLoadChunk, test::chunk_payload(0, half)).header.status,
            Status::kOk);
  std::vector<std::byte> past_end(blob.size() - half.size() + 1, std::byte{1});
  expect_refused(host.send(CommandId::kLoadChunk,
                           test::chunk_payload(static_cast<std::uint32_t>(half.size()), past_end)),
                 Status::kRefused, Reason::kUploadTooLarge);

  EXPECT_EQ(bench.app->coefficient_generation(), generation);
  EXPECT_EQ(bench.runtime->controller_name().view(), "previous");
  EXPECT_EQ(bench.store.records.size(), 1U);
  EXPECT_EQ(bench.app->supervisor().latched_fault(), supervisor::FaultCode::kNone);
  EXPECT_EQ(bench.host->status().uploads_abandoned, 5U);
  bench.tick(100);
  EXPECT_EQ(bench.state(), State::kIdle);
  EXPECT_EQ(bench.dac(), test::kSafeCode);
}

// A blob that arrives intact but fails validation is refused naming the BlobError; ServoApp
// latches kBadCoefficientBlob and keeps the previous controller (app/README.md, "Faults").
TEST(LinkRuntime, CorruptBlobIsRefusedByName) {
  LinkBench bench;
  const std::vector<std::byte> good = test::link_blob();
  bench.load(good, "previous");
  const std::uint32_t generation = bench.app->coefficient_generation();
  std::vector<std::byte> corrupt = good;
  corrupt[100] ^= std::byte{0x04};
  const link::Response r = bench.host->upload(corrupt, "corrupt");
  expect_refused(r, Status::kRefused, Reason::kBlobRejected);
  const link::Refusal detail = test::refusal_of(r);
  EXPECT_EQ(detail.blob_error, static_cast<std::uint8_t>(blob::BlobError::kBadCrc));
  EXPECT_EQ(detail.app_status, static_cast<std::uint8_t>(app::AppStatus::kBlobRejected));
  EXPECT_EQ(link::describe(r), "refused: blob rejected: CRC-32 mismatch at byte offset 12");
  // The rejection latched kBadCoefficientBlob: nothing loads until the host clears it.
  expect_refused(bench.host->send(CommandId::kLoadBegin, test::begin_request(good, "again")),
                 Status::kRefused, Reason::kNotIdle);
  bench.tick(1);
  ASSERT_EQ(bench.host->send(CommandId::kClearFault).header.status, Status::kOk);
  std::vector<std::byte> versioned = good;
  test::put_u32(versioned, 4, 99);
  test::reseal(versioned);
  const link::Refusal version = test::refusal_of(bench.host->upload(versioned, "v99"));
  EXPECT_EQ(version.blob_error, static_cast<std::uint8_t>(blob::BlobError::kBadVersion));

  EXPECT_EQ(bench.app->coefficient_generation(), generation);
  EXPECT_EQ(bench.runtime->controller_name().view(), "previous");
  EXPECT_EQ(bench.app->supervisor().latched_fault(), supervisor::FaultCode::kBadCoefficientBlob);
  EXPECT_EQ(bench.host->status().rejected_blobs, 2U);
  bench.tick(1);
  ASSERT_EQ(bench.host->send(CommandId::kClearFault).header.status, Status::kOk);
  ASSERT_EQ(bench.host->send(CommandId::kArm).header.status, Status::kOk);
}

TEST(LinkRuntime, ControllerForAnotherRateIsRefusedWithBothRates) {
  LinkBench bench;
  const link::Response r = bench.host->upload(test::link_blob(10000.0F), "slow");
  expect_refused(r, Status::kRefused, Reason::kSampleRateMismatch);
  EXPECT_EQ(link::describe(r), "refused: controller designed for 10000 Hz, loop runs at 20000 Hz");
  bench.tick(1);
  ASSERT_EQ(bench.host->send(CommandId::kClearFault).header.status, Status::kOk);
  expect_refused(bench.host->send(CommandId::kArm), Status::kRefused, Reason::kNoController);
}

TEST(LinkRuntime, BlobWithoutThisFormatsControllerIsRefused) {
  LinkBench bench;
  ControllerQ31 q31 = test::sample_controller_q31();
  expect_refused(bench.host->upload(test::serialize({nullptr, &q31}), "q31-only"), Status::kRefused,
                 Reason::kFormatMissing);
}

// A controller that refuses every coefficient set: ServoApp's kControllerRejected, surfaced.
struct RefusingController : test::ScriptedController<F32> {
  ConfigureStatus configure(const Coefficients&) { return ConfigureStatus::kBadK; }
};

TEST(LinkRuntime, ControllerThatRefusesTheCoefficientsIsSurfaced) {
  using App = app::ServoApp<test::FakeBoard, F32, RefusingController>;
  using Runtime = link::BoardRuntime<App, test::FakePort, test::MemoryStore>;
  test::FakeBoard board;
  auto app = std::make_unique<App>(board);
  test::FakePort port;
  test::MemoryStore store;
  Runtime runtime(*app, port, store);
  ASSERT_EQ(runtime.boot(test::link_board_config()).configure, app::AppStatus::kOk);
  test::Host<Runtime, App> host(runtime, *app, port);
  const link::Response r = host.upload(test::link_blob(), "refused");
  expect_refused(r, Status::kRefused, Reason::kControllerRejected);
  EXPECT_EQ(test::refusal_of(r).app_status,
            static_cast<std::uint8_t>(app::AppStatus::kControllerRejected));
  EXPECT_TRUE(store.records.empty());
}

// Q31: a blob whose position full scale cannot hold the configured reference (50 ± 10 µm in
// 32 µm) is refused with ServoApp's kScalingChanged; hello says the firmware is Q31.
TEST(LinkRuntime, Q31BlobWhoseScalingCannotHoldTheReferenceIsRefused) {
  using App = app::ServoApp<test::FakeBoard, Q31, test::ScriptedController<Q31>>;
  using Runtime = link::BoardRuntime<App, test::FakePort, test::MemoryStore>;
  test::FakeBoard board;
  auto app = std::make_unique<App>(board);
  test::FakePort port;
  test::MemoryStore store;
  Runtime runtime(*app, port, store);
  ASSERT_EQ(runtime.boot(test::link_board_config()).configure, app::AppStatus::kOk);
  test::Host<Runtime, App> host(runtime, *app, port);
  link::HelloInfo hello;
  ASSERT_TRUE(link::decode_message(host.send(CommandId::kHello).payload(), hello));
  EXPECT_EQ(hello.numeric, 1);
  ControllerQ31 q31 = test::sample_controller_q31();
  q31.scaling.position_full_scale_um = 32.0F;
  const link::Response r = host.upload(test::serialize({nullptr, &q31}), "narrow");
  expect_refused(r, Status::kRefused, Reason::kScalingChanged);
  q31.scaling.position_full_scale_um = 256.0F;
  app->on_tick();  // the fault latched by the refusal clears once the DAC is at safe
  ASSERT_EQ(host.send(CommandId::kClearFault).header.status, Status::kOk);
  EXPECT_EQ(host.upload(test::serialize({nullptr, &q31}), "wide").header.status, Status::kOk);
}

TEST(LinkRuntime, CommitSavesTheRecordAndTheNextBootLoadsIt) {
  const std::vector<std::byte> blob = test::link_blob();
  std::vector<std::vector<std::byte>> saved;
  {
    LinkBench bench;
    const link::Response r = bench.host->upload(blob, "paper-50hz", 64);
    ASSERT_EQ(r.header.status, Status::kOk);
    link::CommitInfo info;
    ASSERT_TRUE(link::decode_message(r.payload(), info));
    EXPECT_EQ(info.saved, 1);
    EXPECT_EQ(info.blob_crc, crc32(blob));
    EXPECT_EQ(info.coefficient_generation, 1U);
    saved = bench.store.records;
  }
  ASSERT_EQ(saved.size(), 1U);
  EXPECT_EQ(saved[0], test::stored_record(blob, "paper-50hz"));
  LinkBench rebooted(saved);
  EXPECT_EQ(rebooted.boot.load, link::BootLoad::kLoaded);
  EXPECT_EQ(hello_of(rebooted).controller_name.view(), "paper-50hz");
  EXPECT_EQ(rebooted.state(), State::kIdle);

  LinkBench unsaved;
  unsaved.store.save_result = false;
  link::CommitInfo info;
  ASSERT_TRUE(link::decode_message(unsaved.host->upload(blob, "volatile").payload(), info));
  EXPECT_EQ(info.saved, 0);  // active, but not kept
  EXPECT_TRUE(unsaved.app->coefficients_loaded());
}

TEST(LinkRuntime, WatchdogRampsToSafeWhenTheHostFallsSilent) {
  LinkBench bench;
  link::ConfigureRequest c = link::request_from(bench.app->config(), 50);  // 1000 ticks
  ASSERT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
  bench.track();  // the arm frame was the last valid one
  const std::uint32_t armed_at = bench.armed_at;
  while (bench.state() != State::kIdle && bench.app->sample_index() < armed_at + 2000) {
    bench.tick();
  }
  ASSERT_EQ(bench.state(), State::kIdle);
  // Disarmed in the main-loop pass after tick armed_at + 1000, so the next tick ramps.
  EXPECT_EQ(bench.app->sample_index(), armed_at + 1000);
  const std::size_t first = bench.board.dac_.writes.size();
  EXPECT_EQ(bench.dac(), test::kCodeAt4V);
  bench.tick(test::kFaultRampSamples + 10);
  test::expect_bounded_ramp_to_safe(bench.board.dac_.writes, first);
  const link::StatusInfo status = bench.host->status();
  EXPECT_EQ(status.watchdog_trips, 1U);
  EXPECT_EQ(status.watchdog_ms, 50U);
}

TEST(LinkRuntime, WatchdogHoldsWhileTheHostKeepsTalkingAndZeroDisablesIt) {
  LinkBench bench;
  link::ConfigureRequest c = link::request_from(bench.app->config(), 50);
  ASSERT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
  bench.track();
  for (int i = 0; i < 20; ++i) {
    bench.tick(900);
    static_cast<void>(bench.host->status());  // keepalive: any valid command frame
  }
  EXPECT_EQ(bench.state(), State::kTracking);
  ASSERT_EQ(bench.host->send(CommandId::kDisarm).header.status, Status::kOk);
  bench.tick(test::kFaultRampSamples);
  c.watchdog_ms = 0;
  ASSERT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
  ASSERT_EQ(bench.host->send(CommandId::kArm).header.status, Status::kOk);
  bench.tick(40000);  // 2 s of silence
  EXPECT_EQ(bench.state(), State::kTracking);
  EXPECT_EQ(bench.host->status().watchdog_trips, 0U);
}

TEST(LinkRuntime, StopRampsWithinTheSupervisorsRateLimit) {
  LinkBench bench;
  bench.track();
  bench.tick(2 * test::kReferenceRampSamples);  // past the start ramp
  ASSERT_EQ(bench.host->send(CommandId::kStop).header.status, Status::kOk);
  // The reference ramps back to rest (reference.ramp_samples), then the app disarms.
  std::size_t ticks = 0;
  while (bench.state() == State::kTracking && ticks < 10 * test::kReferenceRampSamples) {
    bench.tick();
    ++ticks;
  }
  EXPECT_EQ(bench.state(), State::kIdle);
  EXPECT_LE(ticks, test::kReferenceRampSamples + 1);
  EXPECT_GE(ticks, test::kReferenceRampSamples - 1);
  // The app disarms inside the tick whose reference reached rest: that tick ramps already.
  const std::size_t first = bench.board.dac_.writes.size() - 1;
  bench.tick(test::kFaultRampSamples + 10);
  test::expect_bounded_ramp_to_safe(bench.board.dac_.writes, first);
}

TEST(LinkRuntime, DisarmRampsAtOnce) {
  LinkBench bench;
  bench.track();
  ASSERT_EQ(bench.host->send(CommandId::kDisarm).header.status, Status::kOk);
  EXPECT_EQ(bench.state(), State::kIdle);
  const std::size_t first = bench.board.dac_.writes.size();
  bench.tick(test::kFaultRampSamples + 10);
  test::expect_bounded_ramp_to_safe(bench.board.dac_.writes, first);
  // Stop and disarm are never refused: with nothing to stop they do nothing.
  EXPECT_EQ(bench.host->send(CommandId::kStop).header.status, Status::kOk);
  EXPECT_EQ(bench.host->send(CommandId::kDisarm).header.status, Status::kOk);
}

// Configuring resets the supervisor's command to the safe code: while a disarm still ramps,
// that would be a step, so configure and telemetry wait until the output is there.
TEST(LinkRuntime, ConfigureWaitsUntilTheOutputIsAtTheSafeCode) {
  LinkBench bench;
  bench.track();
  const link::ConfigureRequest c = link::request_from(bench.app->config(), 500);
  ASSERT_EQ(bench.host->send(CommandId::kDisarm).header.status, Status::kOk);
  bench.tick(test::kFaultRampSamples / 2);
  const link::Response ramping = bench.host->send(CommandId::kConfigure, c);
  expect_refused(ramping, Status::kRefused, Reason::kStillRamping);
  EXPECT_EQ(test::refusal_of(ramping).a, bench.app->supervisor().command());
  expect_refused(bench.host->send(CommandId::kTelemetry, link::TelemetryRequest{1, 1, 1}),
                 Status::kRefused, Reason::kStillRamping);
  const std::size_t first = bench.board.dac_.writes.size() - test::kFaultRampSamples / 2;
  bench.tick(test::kFaultRampSamples);
  test::expect_bounded_ramp_to_safe(bench.board.dac_.writes, first);
  EXPECT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
}

TEST(LinkRuntime, ConfigureMapsOntoServoConfigOnlyWhileIdle) {
  LinkBench bench;
  link::ConfigureRequest c = link::request_from(bench.app->config(), 750);
  c.amplitude_um = 20.0F;
  c.frequency_hz = 5.0F;
  c.phase_rad = 0.5F;
  c.ramp_samples = 4000;
  c.antiwindup = 1;
  c.arming_samples = 30;
  c.travel_max_counts = 90000;
  c.injection_amplitude_v = 0.5F;  // shape off: the scripted controller takes no test signal
  c.injection_frequency_hz = 10.0F;
  ASSERT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
  const app::ServoConfig& config = bench.app->config();
  EXPECT_EQ(config.reference.amplitude_um, 20.0F);
  EXPECT_EQ(config.reference.frequency_hz, 5.0F);
  EXPECT_EQ(config.reference.phase_rad, 0.5F);
  EXPECT_EQ(config.reference.ramp_samples, 4000U);
  EXPECT_EQ(config.mode, AntiwindupMode::kWestonPostlethwaite);
  EXPECT_EQ(config.supervisor.arming_samples, 30U);
  EXPECT_EQ(config.supervisor.travel_max_counts, 90000);
  EXPECT_EQ(config.injection.shape, reference::InjectionShape::kOff);
  EXPECT_EQ(config.injection.frequency_hz, 10.0F);
  EXPECT_EQ(config.injection.amplitude_v, 0.5F);
  EXPECT_EQ(config.reference.sample_rate_hz, 20000.0F);  // the board's, not the host's
  EXPECT_EQ(config.um_per_count, 0.0012F);
  EXPECT_EQ(bench.host->status().watchdog_ms, 750U);
  EXPECT_EQ(test::payload_of(link::request_from(config, 750)), test::payload_of(c));

  ASSERT_EQ(
      bench.host->send(CommandId::kTelemetry, link::TelemetryRequest{0x0003, 5, 1}).header.status,
      Status::kOk);
  EXPECT_EQ(bench.app->telemetry().config().channel_mask, 0x0003);
  EXPECT_EQ(bench.app->telemetry().config().decimation, 5U);

  bench.track();
  expect_refused(bench.host->send(CommandId::kConfigure, c), Status::kRefused, Reason::kNotIdle);
  expect_refused(bench.host->send(CommandId::kTelemetry, link::TelemetryRequest{1, 1, 1}),
                 Status::kRefused, Reason::kNotIdle);
  expect_refused(bench.host->send(CommandId::kArm), Status::kRefused, Reason::kNotIdle);
}

// Mode 3, the adaptive internal-model mode, is selectable like the other three and reads back.
TEST(LinkRuntime, ConfigureSelectsTheAdaptiveMode) {
  LinkBench bench;
  link::ConfigureRequest c = link::request_from(bench.app->config(), 750);
  c.antiwindup = static_cast<std::uint8_t>(AntiwindupMode::kAdaptive);
  ASSERT_EQ(bench.host->send(CommandId::kConfigure, c).header.status, Status::kOk);
  EXPECT_EQ(bench.app->config().mode, AntiwindupMode::kAdaptive);
  EXPECT_EQ(link::request_from(bench.app->config(), 750).antiwindup, 3);
  bench.track();
  EXPECT_EQ(bench.app->config().mode, AntiwindupMode::kAdaptive);
}

TEST(LinkRuntime, EveryRefusalSaysWhy) {
  LinkBench bench;
  test::LinkHost& host = *bench.host;
  const link::ConfigureRequest base = link::request_from(bench.app->config(), 500);
  auto configure = [&](auto change) {
    link::ConfigureRequest c = base;
    change(c);
    return host.send(CommandId::kConfigure, c);
  };
  const link::Response waveform = configure([](auto& c) { c.waveform = 2; });
  expect_refused(waveform, Status::kBadRequest, Reason::kBadField);
  EXPECT_EQ(test::refusal_of(waveform).a, link::kFieldWaveform);
  const link::Response antiwindup = configure([](auto& c) { c.antiwindup = 4; });
  expect_refused(antiwindup, Status::kBadRequest, Reason::kBadField);
  EXPECT_EQ(test::refusal_of(antiwindup).a, link::kFieldAntiwindup);
  expect_refused(configure([](auto& c) { c.rest_at_measured_position = 2; }), Status::kBadRequest,
                 Reason::kBadField);
  expect_refused(configure([](auto& c) { c.injection_shape = 3; }), Status::kBadRequest,
                 Reason::kBadField);
  const link::Response watchdog = configure([](auto& c) { c.watchdog_ms = 60001; });
  expect_refused(watchdog, Status::kBadRequest, Reason::kBadField);
  EXPECT_EQ(test::refusal_of(watchdog).a, link::kFieldWatchdog);
  expect_refused(configure([](auto& c) { c.frequency_hz = 15000.0F; }), Status::kRefused,
                 Reason::kBadReference);
  expect_refused(configure([](auto& c) { c.fault_ramp_samples = 0; }), Status::kRefused,
                 Reason::kBadSupervisor);
  expect_refused(configure([](auto& c) {
                   c.injection_shape = 2;
                   c.injection_frequency_hz = 0.0F;
                 }),
                 Status::kRefused, Reason::kBadInjection);
  const std::vector<std::byte> one(1, std::byte{1});
  const link::Response length = host.send(CommandId::kConfigure, one);
  expect_refused(length, Status::kBadRequest, Reason::kBadPayloadLength);
  EXPECT_EQ(link::describe(length), "bad request: payload of 1 bytes, expected 76");
  expect_refused(host.send(CommandId::kHello, one), Status::kBadRequest, Reason::kBadPayloadLength);
  expect_refused(host.send(CommandId::kArm, one), Status::kBadRequest, Reason::kBadPayloadLength);
  expect_refused(host.send(CommandId::kTelemetry, link::TelemetryRequest{1, 0, 1}),
                 Status::kBadRequest, Reason::kBadField);
  const link::Response unknown = host.send(static_cast<CommandId>(0x7F));
  expect_refused(unknown, Status::kBadRequest, Reason::kUnknownCommand);
  EXPECT_EQ(link::describe(unknown), "bad request: unknown command id 127");
  expect_refused(host.send(CommandId::kClearFault), Status::kRefused, Reason::kNoFault);
  expect_refused(host.send(CommandId::kLoadChunk, test::chunk_payload(0, one)), Status::kRefused,
                 Reason::kNoUpload);
  expect_refused(host.send(CommandId::kLoadCommit), Status::kRefused, Reason::kNoUpload);
  expect_refused(host.send(CommandId::kLoadBegin, test::begin_request(one, "bad\nname")),
                 Status::kBadRequest, Reason::kBadName);
  expect_refused(host.send(CommandId::kLoadBegin, test::begin_request({}, "empty")),
                 Status::kBadRequest, Reason::kBadField);
  // Clear-fault while the output still ramps: a fault while tracking at 4 V.
  bench.track();
  bench.board.encoder_.sample.signal_ok = false;
  bench.tick();
  ASSERT_EQ(bench.state(), State::kFault);
  const link::Response ramping = host.send(CommandId::kClearFault);
  expect_refused(ramping, Status::kRefused, Reason::kStillRamping);
  EXPECT_EQ(test::refusal_of(ramping).b, test::kSafeCode);
  bench.tick(test::kFaultRampSamples);
  EXPECT_EQ(host.send(CommandId::kClearFault).header.status, Status::kOk);
  const link::StatusInfo status = host.status();
  EXPECT_EQ(status.state, static_cast<std::uint8_t>(State::kIdle));
  EXPECT_EQ(status.link.bad_crc + status.link.bad_cobs + status.link.bad_format, 0U);
}

// The COBS code bytes of one line (its delimiter excluded).
std::vector<std::uint8_t> cobs_codes(const std::vector<std::byte>& line) {
  std::vector<std::uint8_t> codes;
  for (std::size_t i = 0; i + 1 < line.size(); i += static_cast<std::uint8_t>(line[i])) {
    codes.push_back(static_cast<std::uint8_t>(line[i]));
  }
  return codes;
}

// A chunk of 251 non-zero bytes and a CRC without a zero byte make a run of 255 non-zero bytes:
// the frame's COBS encoding has a full 0xFF block, and the runtime still executes it.
TEST(LinkRuntime, AChunkWithAFullCobsBlockIsExecuted) {
  LinkBench bench;
  std::vector<std::byte> data(251);
  std::vector<std::byte> line;
  for (std::uint8_t tweak = 1; tweak != 0; ++tweak) {
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::byte>(1 + i % 200);
    data[0] = static_cast<std::byte>(tweak);
    line = test::command_frame(0x4242, CommandId::kLoadChunk, test::chunk_payload(0, data));
    const std::vector<std::uint8_t> codes = cobs_codes(line);
    if (std::find(codes.begin(), codes.end(), 0xFF) != codes.end()) break;
  }
  const std::vector<std::uint8_t> codes = cobs_codes(line);
  ASSERT_NE(std::find(codes.begin(), codes.end(), 0xFF), codes.end());
  ASSERT_EQ(
      bench.host->send(CommandId::kLoadBegin, test::begin_request(data, "long")).header.status,
      Status::kOk);
  bench.port.send(line);
  const auto r = bench.host->await_response();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->header.sequence, 0x4242);
  ASSERT_EQ(r->header.status, Status::kOk);
  link::ChunkAck ack;
  ASSERT_TRUE(link::decode_message(r->payload(), ack));
  EXPECT_EQ(ack.received, 251U);
}

TEST(LinkRuntime, ResponsesEchoTheSequenceNumber) {
  LinkBench bench;
  for (const std::uint16_t sequence :
       {std::uint16_t{0}, std::uint16_t{1}, std::uint16_t{0xFFFF}, std::uint16_t{0x0100}}) {
    bench.port.send(test::command_frame(sequence, CommandId::kStatus));
    const auto r = bench.host->await_response();
    ASSERT_TRUE(r.has_value());
    EXPECT_EQ(r->header.sequence, sequence);
    EXPECT_EQ(r->header.command, static_cast<std::uint8_t>(CommandId::kStatus));
    EXPECT_EQ(r->header.status, Status::kOk);
  }
}

TEST(LinkRuntime, AnotherProtocolVersionIsAnsweredNotExecuted) {
  LinkBench bench;
  bench.load(test::link_blob(), "c");
  std::vector<std::byte> line(link::kMaxCommandLineBytes);
  line.resize(
      link::encode_command({0x1234, static_cast<std::uint8_t>(CommandId::kArm), 2}, {}, line));
  bench.port.send(line);
  const auto r = bench.host->await_response();
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->header.status, Status::kVersionMismatch);
  EXPECT_EQ(r->header.sequence, 0x1234);
  link::VersionInfo version;
  ASSERT_TRUE(link::decode_message(r->payload(), version));
  EXPECT_EQ(version.firmware_version, link::kProtocolVersion);
  EXPECT_EQ(bench.state(), State::kIdle);  // not armed
  EXPECT_EQ(bench.host->status().link.bad_version, 1U);
}

TEST(LinkRuntime, BadFramesAreCountedAndGetNoExecution) {
  LinkBench bench;
  bench.load(test::link_blob(), "c");
  const std::uint32_t ok_before = bench.host->status().link.frames_ok;
  std::vector<std::byte> arm = test::command_frame(1, CommandId::kArm);
  std::vector<std::byte> bad_crc = arm;
  bad_crc[3] ^= std::byte{0x20};
  bench.port.send(bad_crc);
  bench.port.send(std::vector<std::byte>{std::byte{0x05}, std::byte{1}, std::byte{0}});  // COBS
  bench.port.send(std::vector<std::byte>(1000, std::byte{0x41}));  // no delimiter for 1000 bytes
  bench.port.send(std::vector<std::byte>{std::byte{0}});
  std::vector<std::byte> body = {std::byte{0x02}, std::byte{1}, std::byte{2}, std::byte{0},
                                 std::byte{0x08}, std::byte{5}};  // length 5, no payload
  std::vector<std::byte> bad_length(link::kMaxCommandLineBytes);
  bad_length.resize(link::seal_frame(body, bad_length));
  bench.port.send(bad_length);
  EXPECT_FALSE(bench.host->await_response(100).has_value());
  EXPECT_EQ(bench.state(), State::kIdle);
  const link::StatusInfo status = bench.host->status();
  EXPECT_EQ(status.link.bad_crc, 1U);
  EXPECT_EQ(status.link.bad_cobs, 1U);
  EXPECT_EQ(status.link.oversized, 1U);
  EXPECT_EQ(status.link.bad_format, 1U);
  EXPECT_EQ(status.link.frames_ok, ok_before + 1);  // the status command itself
}

// A port that takes 3 bytes per write: responses and telemetry frames still arrive whole.
TEST(LinkRuntime, ResponsesAndTelemetryShareThePortWithoutCuttingFrames) {
  LinkBench bench;
  ASSERT_EQ(
      bench.host
          ->send(CommandId::kTelemetry, link::TelemetryRequest{telemetry::kAllChannelsMask, 4, 1})
          .header.status,
      Status::kOk);
  bench.track();
  bench.port.write_limit = 3;
  bench.port.bytes_per_pass = 40;  // frames span several main-loop passes
  std::size_t answered = 0;
  for (std::uint16_t i = 0; i < 200; ++i) {
    bench.port.send(test::command_frame(i, CommandId::kStatus));
    const std::size_t before = bench.host->responses.size();
    bench.tick(40);
    answered += bench.host->responses.size() - before;
  }
  bench.tick(400);
  EXPECT_EQ(answered, 200U);
  const link::StreamCounters& c = bench.host->splitter.counters();
  EXPECT_EQ(c.bad_cobs + c.bad_crc + c.bad_format + c.oversized, 0U);
  // Every frame the channel finished reached the host whole (the last may still be on its way).
  EXPECT_GT(c.telemetry_frames, 200U);
  EXPECT_GE(c.telemetry_frames + 1, bench.app->telemetry().frames_sent());
  EXPECT_EQ(c.responses, bench.host->responses.size());
}

// Each service() call reads at most kReadBytesPerService bytes and executes one command.
TEST(LinkRuntime, ServiceBoundsItsWorkPerCall) {
  LinkBench bench;
  for (std::uint16_t i = 0; i < 10; ++i) bench.port.send(test::command_frame(i, CommandId::kHello));
  bench.port.send(std::vector<std::byte>(500, std::byte{0x33}));
  std::size_t calls = 0;
  while (!bench.port.to_device.empty()) {
    const std::size_t queued = bench.port.to_device.size();
    const std::size_t responses = bench.host->responses.size();
    bench.runtime->service(bench.app->sample_index());
    bench.host->drain();
    EXPECT_LE(queued - bench.port.to_device.size(), test::LinkRuntime::kReadBytesPerService);
    EXPECT_LE(bench.host->responses.size() - responses, 1U);
    ++calls;
  }
  while (bench.host->await_response(4).has_value()) {
  }
  EXPECT_EQ(bench.host->responses.size(), 10U);
  EXPECT_GE(calls, (10 * test::command_frame(0, CommandId::kHello).size() + 500) /
                       test::LinkRuntime::kReadBytesPerService);
}

}  // namespace
