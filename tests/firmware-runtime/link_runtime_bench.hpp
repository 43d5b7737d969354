#pragma once
// A board under host control for the link runtime tests: ServoApp with the scripted controller
// (its output is set by the test, so every DAC code is known) on the fake board, the runtime on
// a fake port and a RAM store, and the host's end of the line.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "blob_test_support.hpp"
#include "fake_board.hpp"
#include "link_test_support.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/link/board_runtime.hpp"
#include "nanoservo/link/config_mapping.hpp"
#include "scripted_controller.hpp"
#include "test_controllers.hpp"

namespace nanoservo::test {

using LinkApp = app::ServoApp<FakeBoard, F32, ScriptedController<F32>>;
using LinkRuntime = link::BoardRuntime<LinkApp, FakePort, MemoryStore>;
using LinkHost = Host<LinkRuntime, LinkApp>;

inline constexpr std::uint32_t kSafeCode = 1000;
inline constexpr std::uint32_t kFaultRampSamples = 50;
inline constexpr std::uint32_t kArmingSamples = 10;
inline constexpr std::uint32_t kReferenceRampSamples = 100;
inline constexpr std::int32_t kRestCount = 41667;   // 50 µm at 1.2 nm
inline constexpr std::uint32_t kCodeAt4V = 419430;  // 4/10 · (2^20 − 1)

inline app::ServoConfig link_board_config() {
  app::ServoConfig config;
  config.supervisor.arming_samples = kArmingSamples;
  config.supervisor.fault_ramp_samples = kFaultRampSamples;
  config.supervisor.safe_dac_code = kSafeCode;
  config.supervisor.travel_min_counts = -1000;
  config.supervisor.travel_max_counts = 100000;
  config.reference.amplitude_um = 10.0F;
  config.reference.offset_um = 50.0F;
  config.reference.frequency_hz = 50.0F;
  config.reference.ramp_samples = kReferenceRampSamples;
  config.telemetry = {telemetry::kLoopSignalsMask, 20, true};
  return config;
}

inline std::vector<std::byte> link_blob(float sample_rate_hz = 20000.0F) {
  ControllerF32 c = sample_controller_f32();
  c.sample_rate_hz = sample_rate_hz;
  return serialize({&c, nullptr});
}

inline std::vector<std::byte> stored_record(std::span<const std::byte> blob, const char* name) {
  std::vector<std::byte> record(link::kRecordHeaderBytes + blob.size());
  link::Name n;
  n.assign(name);
  link::write_record_header(
      std::span<std::byte, link::kRecordHeaderBytes>(record.data(), link::kRecordHeaderBytes), n);
  std::copy(blob.begin(), blob.end(), record.begin() + link::kRecordHeaderBytes);
  return record;
}

struct LinkBench {
  FakeBoard board;
  std::unique_ptr<LinkApp> app = std::make_unique<LinkApp>(board);
  FakePort port;
  MemoryStore store;
  std::unique_ptr<LinkRuntime> runtime;
  std::unique_ptr<LinkHost> host;

  explicit LinkBench(std::vector<std::vector<std::byte>> records = {}) {
    store.records = std::move(records);
    board.encoder_.sample = {kRestCount, true, false};
    app->controller().output = 4.0F;
    runtime = std::make_unique<LinkRuntime>(*app, port, store, "nanoservo test board");
    boot = runtime->boot(link_board_config());
    host = std::make_unique<LinkHost>(*runtime, *app, port);
  }

  // One control tick, then one main-loop pass, as a board's main loop interleaves them.
  void tick(std::size_t n = 1) {
    for (std::size_t i = 0; i < n; ++i) {
      app->on_tick();
      port.new_pass();
      runtime->service(app->sample_index());
      host->drain();
    }
  }

  supervisor::State state() const { return app->supervisor().state(); }
  std::uint32_t dac() const { return board.dac_.writes.back(); }

  // Loads `blob` under `name` and checks the commit.
  void load(std::span<const std::byte> blob, const char* name) {
    const link::Response r = host->upload(blob, name);
    ASSERT_EQ(r.header.status, link::Status::kOk) << link::to_string(r.header.reason);
  }

  // Loads, arms and ticks until tracking.
  void track() {
    load(link_blob(), "bench");
    ASSERT_EQ(host->send(link::CommandId::kArm).header.status, link::Status::kOk);
    armed_at = app->sample_index();
    for (std::size_t i = 0; i < 1000 && state() != supervisor::State::kTracking; ++i) tick();
    ASSERT_EQ(state(), supervisor::State::kTracking);
  }

  link::BootReport boot{};
  std::uint32_t armed_at = 0;  // sample index of the last arm by track()
};

// Expects the DAC codes from `first` on to move monotonically toward the safe code by at most
// the supervisor's step ⌈|Δ| / fault_ramp_samples⌉ per tick (supervisor.hpp, "DAC ramp
// bound") and to reach it within fault_ramp_samples ticks; Δ from the code before `first`.
inline void expect_bounded_ramp_to_safe(const std::vector<std::uint32_t>& writes,
                                        std::size_t first) {
  ASSERT_GT(first, 0U);
  ASSERT_GE(writes.size(), first + kFaultRampSamples);
  const std::uint32_t start = writes[first - 1];
  const std::uint32_t distance = start > kSafeCode ? start - kSafeCode : kSafeCode - start;
  const std::uint32_t bound = (distance + kFaultRampSamples - 1) / kFaultRampSamples;
  for (std::size_t i = first; i < writes.size(); ++i) {
    const std::uint32_t before = writes[i - 1];
    const std::uint32_t now = writes[i];
    const std::uint32_t step = now > before ? now - before : before - now;
    EXPECT_LE(step, bound) << "tick " << i - first;
    const std::uint32_t to_safe_before =
        before > kSafeCode ? before - kSafeCode : kSafeCode - before;
    const std::uint32_t to_safe_now = now > kSafeCode ? now - kSafeCode : kSafeCode - now;
    EXPECT_LE(to_safe_now, to_safe_before) << "tick " << i - first;  // monotone, no overshoot
  }
  EXPECT_EQ(writes[first + kFaultRampSamples - 1], kSafeCode);
}

}  // namespace nanoservo::test
