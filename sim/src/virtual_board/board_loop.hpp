#pragma once
// The virtual board's main loop: the control ticks of ServoApp on the SimBoard, in lockstep
// with simulated time (sim_board.hpp), in batches of 1 ms of simulated time, each followed by
// the board's main-loop work and a wait until the wall clock reaches the batch's end
// (wall_pacer.hpp). On the MCU the ticks are the timer ISR and the main-loop work runs between
// them; here they take turns, so the main loop sees the state between two ticks, as the link
// runtime's commands must (ServoApp's "between samples" entry points).
//
// Link: the main-loop work, one service() per batch: the command link runtime (command_link.hpp),
// which calls the firmware's BoardRuntime several times per batch.
#include <csignal>
#include <cstdint>

#include "nanoservo/sim/sim_board.hpp"
#include "wall_pacer.hpp"

namespace nanoservo::sim {

inline constexpr std::int64_t kTicksPerBatch = kControlRateHz / 1000;  // 1 ms

struct BoardLoopStats {
  std::int64_t ticks = 0;
  double wall_s = 0.0;
  double max_lag_s = 0.0;
};

// Runs until `stop` is set (by a signal handler). `on_lag(lag_s)` is called once when the
// board first falls more than `lag_warning_s` behind the wall clock.
template <class App, class Link, class OnLag>
BoardLoopStats run_board_loop(SimBoard& board, App& servo, Link& link, WallPacer& pacer,
                              const volatile std::sig_atomic_t& stop, double lag_warning_s,
                              OnLag&& on_lag) {
  BoardLoopStats stats;
  bool warned = false;
  while (stop == 0) {
    for (std::int64_t i = 0; i < kTicksPerBatch; ++i) {
      board.begin_tick();
      servo.on_tick();
      board.end_tick();
    }
    stats.ticks += kTicksPerBatch;
    link.service();
    if (!warned && pacer.lag_s(stats.ticks) > lag_warning_s) {
      warned = true;
      on_lag(pacer.lag_s(stats.ticks));
    }
    pacer.wait_until_due(stats.ticks);
  }
  stats.wall_s = pacer.elapsed_s();
  stats.max_lag_s = pacer.max_lag_s();
  return stats;
}

}  // namespace nanoservo::sim
