// The ISR is untouched by the link: ServoApp::on_tick()'s instructions per tick, counted under
// QEMU from the instruction trace (trace_counter.hpp), are the same in the QEMU board image and
// in its `_nolink` build (the same tick handler, the link compiled out, qemu_board_main.cpp),
// both tracking the same controller with the same configuration. on_tick is constant-time in
// its state (target.bench.constant_time_*): in steady tracking it takes one count on the ticks
// that assemble a telemetry record (one in the decimation) and one on the others, so each
// image's tracking ticks must show exactly those counts, and the same ones.
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>
#include <thread>

#include "board_session.hpp"
#include "checks.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "trace_session.hpp"

namespace nanoservo::qemu_board {
namespace {

constexpr std::uint32_t kSettleTicks = 300;  // arming (200 samples) and entering tracking
constexpr std::uint32_t kWindowTicks = 100;  // 5 telemetry periods of steady tracking

using Histogram = std::map<std::uint32_t, std::uint32_t>;  // instructions -> ticks

Histogram histogram(const std::vector<std::uint32_t>& ticks, std::size_t first, std::size_t n) {
  Histogram h;
  for (std::size_t i = first; i < first + n && i < ticks.size(); ++i) ++h[ticks[i]];
  return h;
}

void print(const char* label, const Histogram& h) {
  std::printf("%s:", label);
  for (const auto& [instructions, ticks] : h)
    std::printf(" %u instructions x %u ticks,", instructions, ticks);
  std::printf("\n");
}

// The stage file's own blob (the scenario's controller), which the `_nolink` image arms with.
std::vector<std::byte> stage_blob(const std::string& numeric, const std::filesystem::path& work) {
  const std::vector<std::byte> file = read_file(write_stage_file(work, numeric).string());
  auto input = std::make_unique<closed_loop::LoopInput>();
  if (!closed_loop::decode(file, *input)) throw std::runtime_error("stage file does not decode");
  return {input->blob, input->blob + input->blob_size};
}

// The `_nolink` image arms itself at boot; its window starts once it is surely tracking.
Histogram without_link(const Options& o) {
  TraceSession session = start_traced(o, o.nolink_image, {}, "isr-nolink");
  while (session.qemu->running()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  session.counter->finish();
  const RegionFigures handler = session.counter->handler();
  std::printf(
      "tick handler (stage + on_tick), link compiled out: %llu ticks, %llu..%llu "
      "instructions\n",
      static_cast<unsigned long long>(handler.count), static_cast<unsigned long long>(handler.min),
      static_cast<unsigned long long>(handler.max));
  return histogram(session.counter->on_tick(), kSettleTicks, kWindowTicks);
}

// The board image, driven over the link: the same blob, the scenario's configuration, armed.
std::optional<Histogram> with_link(const Options& o) {
  TraceSession session = start_traced(o, o.launch.image, {}, "isr-link");
  std::uint32_t first = 0;
  {
    LinkClient client(session.qemu->pty());
    const std::string numeric = numeric_of(o.launch.machine);
    const auto committed = ok_payload<link::CommitInfo>(
        upload(client, stage_blob(numeric, o.launch.work), "scenario"));
    const auto configured = client.request(link::CommandId::kConfigure,
                                           scenario_configuration(numeric), kAnswerTimeout);
    const auto armed =
        client.request(link::CommandId::kArm, std::span<const std::byte>{}, kAnswerTimeout);
    auto s = wait_samples(client, 20'000, 2);
    const bool ok = check(committed && configured && armed && s && s->state == 2,
                          "the board image loads, configures, arms and tracks");
    if (!ok) return std::nullopt;
    first = s->sample_index + kSettleTicks;
    s = wait_samples(client, kSettleTicks + kWindowTicks + 100);
    if (!check(s && s->state == 2, "still tracking at the window's end")) return std::nullopt;
  }
  session.qemu->stop();
  session.counter->finish();
  return histogram(session.counter->on_tick(), first, kWindowTicks);
}

}  // namespace

int run_isr_untouched(const Options& o) {
  const Histogram without = without_link(o);
  const std::optional<Histogram> with = with_link(o);
  if (!with) return 1;
  print("on_tick, link compiled out (tracking)", without);
  print("on_tick, link compiled in (tracking)", *with);
  std::uint32_t ticks = 0;
  for (const auto& [instructions, n] : *with) ticks += n;
  bool ok = check(ticks == kWindowTicks, "every tick of the window counted");
  ok = check(without.size() == 2, "two per-tick counts in steady tracking (record or not)") && ok;
  std::map<std::uint32_t, bool> counts_with, counts_without;
  for (const auto& [instructions, n] : *with) counts_with[instructions] = true;
  for (const auto& [instructions, n] : without) counts_without[instructions] = true;
  ok = check(counts_with == counts_without,
             "on_tick's instructions per tick are the same with the link compiled in") &&
       ok;
  return ok ? 0 : 1;
}

}  // namespace nanoservo::qemu_board
