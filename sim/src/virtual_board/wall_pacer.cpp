#include "wall_pacer.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace nanoservo::sim {
namespace {

double seconds_between(const timespec& from, const timespec& to) {
  return static_cast<double>(to.tv_sec - from.tv_sec) +
         1e-9 * static_cast<double>(to.tv_nsec - from.tv_nsec);
}

timespec after(const timespec& t, double seconds) {
  const double whole = std::floor(seconds);
  timespec out = t;
  out.tv_sec += static_cast<time_t>(whole);
  out.tv_nsec += static_cast<long>((seconds - whole) * 1e9);
  if (out.tv_nsec >= 1000000000L) {
    out.tv_nsec -= 1000000000L;
    ++out.tv_sec;
  }
  return out;
}

}  // namespace

WallPacer::WallPacer(double ticks_per_second, double speed)
    : seconds_per_tick_(1.0 / (ticks_per_second * speed)) {
  clock_gettime(CLOCK_MONOTONIC, &start_);
}

double WallPacer::due_s(std::int64_t ticks) const {
  return static_cast<double>(ticks) * seconds_per_tick_;
}

double WallPacer::elapsed_s() const {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return seconds_between(start_, now);
}

double WallPacer::lag_s(std::int64_t ticks) const {
  return std::max(0.0, elapsed_s() - due_s(ticks));
}

void WallPacer::wait_until_due(std::int64_t ticks) {
  const double lag = lag_s(ticks);
  max_lag_s_ = std::max(max_lag_s_, lag);
  if (lag > 0.0) return;  // late: the next batch runs at once, catching up
  const timespec due = after(start_, due_s(ticks));
  // Absolute: a wake-up late by the scheduler does not shift the batches after it.
  clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr);
}

}  // namespace nanoservo::sim
