// The main loop's link work is bounded: instructions per BoardRuntime::service() call, counted
// under QEMU from the instruction trace (trace_counter.hpp) while the host sends every kind of
// frame, the largest first: hello (the longest response), status, configure (the longest
// request but a chunk), telemetry, load-begin, the 200-byte load chunks, load-commit (the blob's
// validation), arm, and tracking with telemetry at decimation 1 and every channel (a response
// and four telemetry frames in one call).
#include <cstdio>

#include "board_session.hpp"
#include "checks.hpp"
#include "nanoservo/supervisor/fault_codes.hpp"
#include "trace_session.hpp"

namespace nanoservo::qemu_board {
namespace {

// The worst call is the load-commit: up to 65 750 instructions on mps2-an386 and 87 737 on
// mps2-an385 for the 941-byte paper-50hz blob (its CRC-32, the blob's own CRC and field-by-field
// validation, the controller's configure, the record for the store); every other call took at
// most 18 728 (a configure on mps2-an385: float conversions in soft-float) and 15 902 (a
// response with four telemetry frames of every channel). A commit's work grows at most
// linearly with the blob, so the largest blob the link accepts (link::kMaxBlobBytes, 3 902
// bytes) costs at most 87 737 x 3902 / 941 = 363 815: the bound is 370 000. At one instruction
// per cycle on the 170 MHz G474 that is 2.2 ms of main-loop time (the ISR preempts it), far
// inside the host's 100 ms keep-alive period and the 500 ms watchdog.
constexpr std::uint64_t kCommitInstructions = 87'737;
constexpr std::uint64_t kCommitBlobBytes = 941;
constexpr std::uint64_t kBoundInstructions = 370'000;
static_assert(kBoundInstructions >= kCommitInstructions * link::kMaxBlobBytes / kCommitBlobBytes,
              "the bound must cover the commit of the largest blob the link accepts");

constexpr auto kNoPayload = std::span<const std::byte>{};

void phase(TraceCounter& trace, const char* name) {
  trace.settle(200'000);  // the last phase's calls have left QEMU's log buffer
  trace.set_phase(name);
}

// In this image every service() call runs with interrupts masked (qemu_board_main.cpp,
// `measure`), and the load-commit takes longer than a control period (50 000 instructions at
// -icount shift=0): the tick it holds back runs late, and when the commit ends within on_tick's
// length of the next SysTick wrap, on_tick counts that wrap as an overrun and the supervisor
// latches kDeadlineOverrun. A board's main loop is never masked (the smoke and board_run checks
// arm after a load), so that fault, and only that one, is the measurement's and is cleared.
bool clear_measurement_overrun(LinkClient& client) {
  const auto s = status(client);
  if (!check(s.has_value(), "status after the load")) return false;
  if (s->latched_fault != static_cast<std::uint8_t>(supervisor::FaultCode::kDeadlineOverrun)) {
    return true;
  }
  const auto cleared = client.request(link::CommandId::kClearFault, kNoPayload, kAnswerTimeout);
  return check(cleared && cleared->header.status == link::Status::kOk,
               "clear the overrun of the masked load-commit");
}

bool drive(LinkClient& client, TraceCounter& trace, const Options& o) {
  const std::string numeric = numeric_of(o.launch.machine);
  bool ok = true;
  phase(trace, "hello");
  for (int i = 0; i < 3; ++i) ok = check(hello(client).has_value(), "hello") && ok;
  phase(trace, "status");
  for (int i = 0; i < 3; ++i) ok = check(status(client).has_value(), "status") && ok;
  phase(trace, "configure");
  const auto configured =
      client.request(link::CommandId::kConfigure, scenario_configuration(numeric), kAnswerTimeout);
  ok = check(configured && configured->header.status == link::Status::kOk, "configure") && ok;
  phase(trace, "telemetry");
  const auto telemetry = client.request(link::CommandId::kTelemetry,
                                        link::TelemetryRequest{0xFFFF, 1, 1}, kAnswerTimeout);
  ok = check(telemetry && telemetry->header.status == link::Status::kOk,
             "telemetry: every channel, decimation 1") &&
       ok;
  const std::vector<std::byte> blob = read_file(o.controller.string());
  const auto committed = ok_payload<link::CommitInfo>(
      upload(client, blob, "paper-50hz", [&](const char* step) { phase(trace, step); }));
  ok = check(committed.has_value(), "load paper-50hz") && ok;
  ok = clear_measurement_overrun(client) && ok;
  phase(trace, "arm");
  const auto armed = client.request(link::CommandId::kArm, kNoPayload, kAnswerTimeout);
  ok = check(armed && armed->header.status == link::Status::kOk, "arm") && ok;
  phase(trace, "tracking, status + telemetry");
  const auto s = wait_samples(client, 600);
  ok = check(s && s->state == 2, "tracking") && ok;
  phase(trace, "stop");
  const auto stopped = client.request(link::CommandId::kStop, kNoPayload, kAnswerTimeout);
  ok = check(stopped && stopped->header.status == link::Status::kOk, "stop") && ok;
  phase(trace, "after");
  return ok;
}

}  // namespace

int run_service_bound(const Options& o) {
  TraceSession session = start_traced(o, o.launch.image, {"measure"}, "service-bound");
  TraceCounter& trace = *session.counter;
  bool ok = false;
  {
    LinkClient client(session.qemu->pty());
    ok = drive(client, trace, o);
    trace.settle(200'000);
  }
  session.qemu->stop();
  std::uint64_t worst = 0;
  for (const auto& [name, f] : trace.service_by_phase()) {
    std::printf("service() during %s: %llu calls, %llu..%llu instructions\n", name.c_str(),
                static_cast<unsigned long long>(f.count), static_cast<unsigned long long>(f.min),
                static_cast<unsigned long long>(f.max));
    worst = std::max(worst, f.max);
  }
  const RegionFigures handler = trace.handler();
  std::printf("tick handler (stage + on_tick): %llu ticks, %llu..%llu instructions\n",
              static_cast<unsigned long long>(handler.count),
              static_cast<unsigned long long>(handler.min),
              static_cast<unsigned long long>(handler.max));
  std::printf("worst-case instructions per service() call: %llu (bound %llu)\n",
              static_cast<unsigned long long>(worst),
              static_cast<unsigned long long>(kBoundInstructions));
  ok = check(worst > 0 && worst <= kBoundInstructions, "the longest service() call is bounded") &&
       ok;
  return ok ? 0 : 1;
}

}  // namespace nanoservo::qemu_board
