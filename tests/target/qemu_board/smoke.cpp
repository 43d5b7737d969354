// The link smoke test: the flow `nanoservo board` runs against the virtual board, against the
// QEMU board image with the command handler on the target's instruction set: hello (the numeric
// format of the core), status idle, load paper-50hz, configure (the scenario's), arm, a short
// track with telemetry arriving, stop, and back to idle with no overrun and no fault.
#include <cstdio>

#include "board_session.hpp"
#include "checks.hpp"

namespace nanoservo::qemu_board {
namespace {

constexpr std::uint8_t kIdle = 0, kTracking = 2;
constexpr std::uint32_t kTrackSamples = 10'000;  // 0.5 s of tracking

bool check_boot(LinkClient& client, const std::string& numeric) {
  auto h = hello(client);
  if (!h) {
    // A first hello can go unanswered for 10 s while telemetry keeps arriving (cause not
    // found): a second one tells a lost command from a board that does not answer, and the
    // warning keeps each loss in the log.
    const link::StreamCounters& c = client.counters();
    std::printf("warning: hello unanswered (%u telemetry frames, bad crc %u cobs %u); again\n",
                c.telemetry_frames, c.bad_crc, c.bad_cobs);
    h = hello(client);
  }
  if (!check(h.has_value(), "hello answered")) return false;
  std::printf("hello: protocol %u, numeric %s, loop %.0f Hz, firmware '%.*s', controller %u\n",
              h->protocol_version, h->numeric == 1 ? "q31" : "f32",
              static_cast<double>(h->loop_rate_hz), static_cast<int>(h->firmware_id.size),
              h->firmware_id.chars.data(), h->controller_loaded);
  bool ok = check(h->protocol_version == link::kProtocolVersion, "protocol version 1");
  ok = check(h->numeric == (numeric == "q31" ? 1 : 0), "numeric format of the core") && ok;
  ok = check(h->loop_rate_hz == 20000.0F, "loop rate 20 kHz") && ok;
  ok = check(h->controller_loaded == 0, "boots without a controller") && ok;
  const auto s = status(client);
  if (!check(s.has_value(), "status answered")) return false;
  print_status("boot", *s);
  return check(s->state == kIdle && s->fault_count == 0, "boots idle, no fault") && ok;
}

bool load_and_arm(LinkClient& client, const Options& o, const std::string& numeric) {
  bool ok = check(load_controller(client, o.controller.string()), "paper-50hz accepted");
  const auto h = hello(client);
  ok = check(h && h->controller_loaded == 1 && h->controller_name.size == 10,
             "hello names the loaded controller") &&
       ok;
  const auto configured =
      client.request(link::CommandId::kConfigure, scenario_configuration(numeric), kAnswerTimeout);
  ok = check(configured && configured->header.status == link::Status::kOk,
             "configure (the scenario's reference and limits)") &&
       ok;
  const auto armed =
      client.request(link::CommandId::kArm, std::span<const std::byte>{}, kAnswerTimeout);
  return check(armed && armed->header.status == link::Status::kOk, "arm") && ok;
}

bool track_and_stop(LinkClient& client) {
  auto s = wait_samples(client, 20'000, kTracking);
  if (!check(s && s->state == kTracking, "tracking after arming")) return false;
  const std::uint32_t frames_before = client.counters().telemetry_frames;
  s = wait_samples(client, kTrackSamples);
  if (!check(s.has_value(), "status while tracking")) return false;
  print_status("tracking", *s);
  const std::uint32_t frames = client.counters().telemetry_frames - frames_before;
  std::printf("telemetry: %u frames decoded during %u samples of tracking\n", frames,
              kTrackSamples);
  bool ok = check(s->state == kTracking, "still tracking (no fault, no watchdog trip)");
  // The boot configuration's decimation is 20: one record per ms; allow the first and last.
  ok = check(frames + 2 >= kTrackSamples / 20, "telemetry frames arrive at the decimated rate") &&
       ok;
  const auto stopped =
      client.request(link::CommandId::kStop, std::span<const std::byte>{}, kAnswerTimeout);
  ok = check(stopped && stopped->header.status == link::Status::kOk, "stop") && ok;
  s = wait_samples(client, 40'000, kIdle);
  if (!check(s.has_value(), "status after stop")) return false;
  print_status("stopped", *s);
  ok = check(s->state == kIdle, "idle after stop") && ok;
  return check(s->overruns == 0 && s->fault_count == 0, "no overrun, no fault") && ok;
}

}  // namespace

bool check(bool ok, const std::string& what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAIL", what.c_str());
  return ok;
}

int run_smoke(const Options& o) {
  const std::string numeric = numeric_of(o.launch.machine);
  QemuProcess qemu(o.launch);
  std::printf("QEMU board %s (%s) on %s\n", o.launch.machine.c_str(), numeric.c_str(),
              qemu.pty().c_str());
  LinkClient client(qemu.pty());
  bool ok = check_boot(client, numeric);
  ok = ok && load_and_arm(client, o, numeric);
  ok = ok && track_and_stop(client);
  const link::StreamCounters& c = client.counters();
  std::printf("host: %u responses, %u telemetry frames, %u missing records, bad crc %u cobs %u\n",
              c.responses, c.telemetry_frames, c.missing_records, c.bad_crc, c.bad_cobs);
  ok = check(c.bad_crc == 0 && c.bad_cobs == 0, "the host decoded every frame") && ok;
  return ok ? 0 : 1;
}

}  // namespace nanoservo::qemu_board
