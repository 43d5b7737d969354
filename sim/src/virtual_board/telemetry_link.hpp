#pragma once
// What the virtual board serves on its port until the command link runtime (firmware/link) is
// wired in: the firmware's telemetry frames, as ServoApp::service_telemetry() frames them, and
// nothing else (bytes from the host are read and dropped). It is the runtime's stand-in at the
// one integration point, board_loop.hpp's Link parameter.
//
// ServoApp frames onto the board's telemetry sink, which on a SimBoard is a buffer
// (SimTelemetry): this adapter lets the app frame into that buffer and moves the frames on to
// the port. A frame the port takes only in part is finished first on the next call, before
// the app frames anything new, so no frame is ever cut and a slow client makes the firmware's
// ring fill and count its overflow, as a UART that cannot keep up would.
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "nanoservo/sim/sim_board.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::sim {

template <class App, class Port>
class TelemetryOnlyLink {
 public:
  // Frames per call: the ring's capacity, so a 1 ms batch of ticks at decimation 1 (20
  // records) drains in one call.
  static constexpr std::size_t kMaxFrames = 64;

  TelemetryOnlyLink(App& servo, SimBoard& board, Port& port)
      : servo_(servo), board_(board), port_(port) {}

  void service() {
    drop_input();
    if (!flush_backlog()) return;
    board_.set_telemetry_buffer(frames_);
    servo_.service_telemetry(kMaxFrames);
    const std::span<const std::byte> framed = board_.telemetry().captured();
    const std::size_t sent = port_.write(framed);
    backlog_.assign(framed.begin() + static_cast<std::ptrdiff_t>(sent), framed.end());
  }

 private:
  bool flush_backlog() {
    if (backlog_.empty()) return true;
    const std::size_t sent = port_.write(backlog_);
    backlog_.erase(backlog_.begin(), backlog_.begin() + static_cast<std::ptrdiff_t>(sent));
    return backlog_.empty();
  }

  void drop_input() {
    std::array<std::byte, 256> in{};
    while (port_.read(in) == in.size()) {
    }
  }

  App& servo_;
  SimBoard& board_;
  Port& port_;
  std::array<std::byte, kMaxFrames * telemetry::kMaxFrameBytes> frames_{};
  std::vector<std::byte> backlog_;
};

}  // namespace nanoservo::sim
