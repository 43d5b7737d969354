#include "board_link.hpp"

#include <cstdio>
#include <thread>

#include "cli_support.hpp"
#include "nanoservo/link/describe_response.hpp"
#include "nanoservo/supervisor/fault_codes.hpp"
#include "nanoservo/supervisor/supervisor.hpp"

namespace nanoservo::cli {
namespace {

std::string hex32(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

const char* boot_load_name(std::uint8_t load) {
  switch (static_cast<link::BootLoad>(load)) {
    case link::BootLoad::kNoRecord:
      return "no stored controller";
    case link::BootLoad::kLoaded:
      return "stored controller loaded";
    case link::BootLoad::kRecordUnreadable:
      return "stored record unreadable";
    case link::BootLoad::kRejected:
      return "stored blob rejected";
  }
  return "unknown";
}

}  // namespace

void with_board(const BoardOptions& options, const std::function<void(board::BoardSession&)>& body,
                const std::string& lost_suffix) {
  std::optional<board::BoardSession> session;
  try {
    session.emplace(options.port, options.baud);
  } catch (const board::PortError& e) {
    throw UserError(e.what());
  }
  try {
    body(*session);
  } catch (const board::VersionMismatch& e) {
    throw UserError(std::string(e.what()) + " (" + options.port + ")");
  } catch (const board::NoResponse& e) {
    throw DeviceLost(e.what() + lost_suffix);
  } catch (const board::PortLost& e) {
    throw DeviceLost(e.what() + lost_suffix);
  }
}

void expect_ok(const link::Response& r, link::CommandId command) {
  if (r.header.status == link::Status::kOk) return;
  throw UserError(std::string(link::to_string(command)) + ": " + link::describe(r));
}

link::HelloInfo hello(board::BoardSession& session) {
  const link::Response r = session.request(link::CommandId::kHello);
  expect_ok(r, link::CommandId::kHello);
  link::HelloInfo h;
  if (!link::decode_message(r.payload(), h)) {
    throw UserError("hello: the board's answer (" + std::to_string(r.size) +
                    " bytes) is not a hello payload");
  }
  return h;
}

link::StatusInfo status(board::BoardSession& session) {
  const link::Response r = session.request(link::CommandId::kStatus);
  expect_ok(r, link::CommandId::kStatus);
  link::StatusInfo s;
  if (!link::decode_message(r.payload(), s)) {
    throw UserError("status: the board's answer (" + std::to_string(r.size) +
                    " bytes) is not a status payload");
  }
  return s;
}

std::string state_name(std::uint8_t state) {
  return supervisor::to_string(static_cast<supervisor::State>(state));
}

std::string describe(const link::HelloInfo& h) {
  char text[512];
  const std::string controller =
      h.controller_loaded != 0
          ? std::string(h.controller_name.view()) + " (CRC-32 " + hex32(h.controller_crc) + ")"
          : std::string("none");
  std::snprintf(text, sizeof text,
                "firmware   %.*s, build %.*s, protocol version %u\n"
                "loop       %g Hz, %s\n"
                "controller %s\n"
                "upload     blobs up to %u bytes, chunks of %u\n",
                static_cast<int>(h.firmware_id.size), h.firmware_id.chars.data(),
                static_cast<int>(h.build_hash.size), h.build_hash.chars.data(), h.protocol_version,
                static_cast<double>(h.loop_rate_hz), h.numeric == 1 ? "q31" : "f32",
                controller.c_str(), h.max_blob_bytes, h.max_chunk_bytes);
  return text;
}

std::string describe(const link::StatusInfo& s) {
  const auto fault = static_cast<supervisor::FaultCode>(s.latched_fault);
  const link::LinkCounters& l = s.link;
  const auto& c = s.max_cycles.cycles;
  char text[1024];
  std::snprintf(
      text, sizeof text,
      "state      %s, latched fault %s (mask 0x%04x, %u since boot)\n"
      "boot       %s\n"
      "upload     %s, %u bytes received, %u abandoned\n"
      "sample     %u\n"
      "link       %u frames ok; bad: COBS %u, CRC %u, version %u, format %u, oversized %u\n"
      "watchdog   %u ms, %u trips\n"
      "telemetry  %u frames, %u records dropped\n"
      "overruns   %u; blobs rejected %u; coefficient generation %u\n"
      "max cycles encoder %u, checks %u, reference %u, control %u, output %u, telemetry %u, "
      "total %u\n",
      state_name(s.state).c_str(), supervisor::to_string(fault), s.fault_mask, s.fault_count,
      boot_load_name(s.boot_load), s.upload_active != 0 ? "in progress" : "none", s.upload_received,
      s.uploads_abandoned, s.sample_index, l.frames_ok, l.bad_cobs, l.bad_crc, l.bad_version,
      l.bad_format, l.oversized, s.watchdog_ms, s.watchdog_trips, s.telemetry_frames,
      s.telemetry_overflows, s.overruns, s.rejected_blobs, s.coefficient_generation, c[0], c[1],
      c[2], c[3], c[4], c[5], c[6]);
  return text;
}

link::StatusInfo stop_and_wait(board::BoardSession& session, std::chrono::milliseconds bound) {
  expect_ok(session.request(link::CommandId::kStop), link::CommandId::kStop);
  const auto end = std::chrono::steady_clock::now() + bound;
  for (;;) {
    const link::StatusInfo s = status(session);
    if (s.state != static_cast<std::uint8_t>(supervisor::State::kArming) &&
        s.state != static_cast<std::uint8_t>(supervisor::State::kTracking)) {
      return s;
    }
    if (std::chrono::steady_clock::now() >= end) {
      throw board::NoResponse("stop: the board is still " + state_name(s.state) + " after " +
                              std::to_string(bound.count()) + " ms");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace nanoservo::cli
