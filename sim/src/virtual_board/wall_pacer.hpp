#pragma once
// Paces lockstep-simulated time to the wall clock: the board runs its ticks in batches, and
// after each batch waits until the wall clock reaches the batch's simulated end (divided by
// the speed). Simulated time stays exact whatever the host does: a host that cannot keep up
// makes the board run late, never skip or stretch a tick, and the pacer says by how much.
#include <cstdint>
#include <ctime>

namespace nanoservo::sim {

class WallPacer {
 public:
  // `ticks_per_second`: the loop rate; `speed`: simulated seconds per wall second (> 0).
  WallPacer(double ticks_per_second, double speed);

  // Waits until `ticks` simulated ticks are due on the wall clock. Returns early on a signal
  // (EINTR), so the caller can see a stop request.
  void wait_until_due(std::int64_t ticks);

  // How far the board is behind the wall clock now (0 when on time), in wall seconds.
  [[nodiscard]] double lag_s(std::int64_t ticks) const;
  [[nodiscard]] double max_lag_s() const { return max_lag_s_; }
  [[nodiscard]] double elapsed_s() const;

 private:
  [[nodiscard]] double due_s(std::int64_t ticks) const;

  double seconds_per_tick_;
  timespec start_{};
  double max_lag_s_ = 0.0;
};

}  // namespace nanoservo::sim
