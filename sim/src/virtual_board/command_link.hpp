#pragma once
// The virtual board's main-loop work: the firmware's command link runtime (firmware/link,
// README.md), as the NUCLEO's main loop runs it, over the app, the board's PtyPort and a
// NullStore (a virtual board keeps no controller across runs, like a board without flash).
// The runtime answers the host's commands and writes the app's telemetry frames itself.
//
// How often per batch: the runtime's work per call is bounded (firmware/link/README.md, "The
// runtime's work per call": 64 bytes read, one command, 4 telemetry frames). An MCU's main loop
// calls it thousands of times between two milliseconds; run_board_loop calls service() once
// per 1 ms batch, so this calls the runtime kServicesPerBatch times there. 16 calls read up to
// 1024 bytes a millisecond (a 214-byte load-chunk frame in 4 calls, so a 10-chunk upload takes
// about 10 round trips instead of 40 ms of reading), execute up to 16 commands, and frame up to
// 64 records: more than the 20 a batch produces at decimation 1, so the ring never overflows on
// the board's side. The calls that find nothing to do cost a port read each.
#include <cstddef>

#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/link/board_runtime.hpp"
#include "nanoservo/link/controller_store.hpp"

namespace nanoservo::sim {

inline constexpr std::size_t kServicesPerBatch = 16;

template <class App, class Port>
class CommandLink {
 public:
  using Runtime = link::BoardRuntime<App, Port, link::NullStore>;

  CommandLink(App& servo, Port& port, const char* firmware_id)
      : servo_(servo), runtime_(servo, port, store_, firmware_id) {}

  // Safe boot: idle at the safe DAC code, no controller (the NullStore holds none).
  link::BootReport boot(const app::ServoConfig& board_config) {
    return runtime_.boot(board_config);
  }

  void service() {
    for (std::size_t i = 0; i < kServicesPerBatch; ++i) runtime_.service(servo_.sample_index());
  }

  [[nodiscard]] const Runtime& runtime() const { return runtime_; }

 private:
  App& servo_;
  link::NullStore store_{};
  Runtime runtime_;
};

}  // namespace nanoservo::sim
