#include "board_session.hpp"

#include <cstdio>
#include <thread>

#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/link/config_mapping.hpp"
#include "virtual_stage.hpp"

namespace nanoservo::qemu_board {

std::optional<link::HelloInfo> hello(LinkClient& client) {
  return ok_payload<link::HelloInfo>(
      client.request(link::CommandId::kHello, std::span<const std::byte>{}, kAnswerTimeout));
}

std::optional<link::StatusInfo> status(LinkClient& client) {
  return ok_payload<link::StatusInfo>(
      client.request(link::CommandId::kStatus, std::span<const std::byte>{}, kAnswerTimeout));
}

bool load_controller(LinkClient& client, const std::string& controller) {
  const std::vector<std::byte> blob = read_file(controller);
  const auto committed = ok_payload<link::CommitInfo>(upload(client, blob, "paper-50hz"));
  if (committed) {
    std::printf("load: %zu bytes accepted, CRC-32 %08x, generation %u, saved %u\n", blob.size(),
                committed->blob_crc, committed->coefficient_generation, committed->saved);
  }
  return committed.has_value();
}

link::ConfigureRequest scenario_configuration(const std::string& numeric) {
  sim::VirtualStageOptions options;
  options.numeric = numeric;
  const sim::VirtualStage stage = sim::describe_virtual_stage(options);
  return link::request_from(closed_loop::servo_config(stage.loop.input), 500);
}

std::optional<link::StatusInfo> wait_samples(LinkClient& client, std::uint32_t samples,
                                             std::optional<std::uint8_t> state) {
  std::optional<link::StatusInfo> s = status(client);
  if (!s) return s;
  const std::uint32_t start = s->sample_index;
  while (s && s->sample_index - start < samples && (!state || s->state != *state)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    s = status(client);
  }
  return s;
}

void print_status(const char* label, const link::StatusInfo& s) {
  std::printf(
      "%s: state %u fault %u, sample %u, overruns %u, frames ok %u, bad cobs %u crc %u version %u "
      "format %u oversized %u, telemetry frames %u overflows %u, faults %u, watchdog trips %u, "
      "max step cycles %u\n",
      label, s.state, s.latched_fault, s.sample_index, s.overruns, s.link.frames_ok,
      s.link.bad_cobs, s.link.bad_crc, s.link.bad_version, s.link.bad_format, s.link.oversized,
      s.telemetry_frames, s.telemetry_overflows, s.fault_count, s.watchdog_trips,
      s.max_cycles.cycles[6]);
}

}  // namespace nanoservo::qemu_board
