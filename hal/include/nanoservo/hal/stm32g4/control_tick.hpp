#pragma once
// TIM6 as the control tick (ControlTick concept), RM0440 §31 basic timers.
// The update interrupt starts each step. Overrun: begin_step() acknowledges the update flag;
// if end_step() finds it set again, the next tick came while this step was still running. The
// count is kept, and the pending interrupt runs the next step at once (no tick is lost, the
// supervisor decides what a deadline miss means).
#include <cstdint>

#include "nanoservo/hal/cortex_m/nvic.hpp"
#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

namespace nanoservo::hal::stm32g4 {

// The reload of a basic timer counting kTimerClockHz (PSC = 0) to update at kTickRateHz, and
// whether the timer can do it. start() refuses at compile time what this rejects; the predicates
// are public so that tests/hal/control_tick_test.cpp can show a rejected configuration.
template <std::uint32_t kTimerClockHz, std::uint32_t kTickRateHz>
struct BasicTimerTiming {
  // Timer clocks per tick, the nearest integer: the counter runs 0..ARR, ARR + 1 clocks.
  static constexpr std::uint64_t kClocksPerTick =
      kTickRateHz == 0 ? 0 : (std::uint64_t{kTimerClockHz} + kTickRateHz / 2) / kTickRateHz;
  // TIM6's ARR has 16 bits, and the counter is blocked while ARR is 0 (RM0440 §31, TIMx_ARR),
  // so a tick lasts 2 to 2^16 timer clocks.
  static constexpr bool kReloadInRange = kClocksPerTick >= 2 && kClocksPerTick <= 0x1'0000;
  // ServoApp runs a design only if the configured loop rate is the rate it was discretized at
  // to within 1 ppm (same_sample_rate, control/coefficients.hpp); the tick must run at the
  // configured rate to within the same 1 ppm, or the loop would run the design at a rate it was
  // not accepted for. The tick's rate is clock / clocks, so its relative error is
  // |clock - rate * clocks| / (rate * clocks), the distance from the clock at which the reload
  // would be exact.
  static constexpr std::uint64_t kExactClockHz = std::uint64_t{kTickRateHz} * kClocksPerTick;
  static constexpr std::uint64_t kDivisionErrorHz =
      kExactClockHz > kTimerClockHz ? kExactClockHz - kTimerClockHz : kTimerClockHz - kExactClockHz;
  static constexpr bool kRateWithinTolerance =
      kClocksPerTick != 0 && kDivisionErrorHz * 1'000'000U <= kExactClockHz;
  static constexpr bool kValid = kReloadInRange && kRateWithinTolerance;
  static constexpr std::uint32_t kReload = static_cast<std::uint32_t>(kClocksPerTick - 1U);
};

template <RegisterBus Bus, std::uintptr_t kTimer>
class BasicTimerTick {
 public:
  static constexpr unsigned kHighestPriority = 0;

  // kTimerClockHz: the timer's kernel clock (APB1 timer clock); kTickRateHz: the control rate.
  template <std::uint32_t kTimerClockHz, std::uint32_t kTickRateHz>
  void start(unsigned irq) {
    using Timing = BasicTimerTiming<kTimerClockHz, kTickRateHz>;
    static_assert(Timing::kReloadInRange,
                  "TIM6 cannot divide this timer clock down to this tick rate: ARR = clock / rate "
                  "- 1 must lie in [1, 65535] (PSC = 0)");
    static_assert(Timing::kRateWithinTolerance,
                  "the timer clock is not a multiple of the tick rate to within 1 ppm");
    Bus::write(kTimer + tim::kCr1, tim::kCr1Urs);
    Bus::write(kTimer + tim::kPsc, 0U);
    Bus::write(kTimer + tim::kArr, Timing::kReload);
    Bus::write(kTimer + tim::kEgr, tim::kEgrUg);  // load PSC and ARR now
    Bus::write(kTimer + tim::kSr, 0U);
    Bus::write(kTimer + tim::kDier, tim::kDierUie);
    cortex_m::nvic_enable<Bus>(irq, kHighestPriority, kNvicPriorityBits);
    Bus::write(kTimer + tim::kCr1, tim::kCr1Urs | tim::kCr1Cen);
  }

  void begin_step() { Bus::write(kTimer + tim::kSr, ~tim::kSrUif); }

  void end_step() {
    if ((Bus::read(kTimer + tim::kSr) & tim::kSrUif) != 0U) ++overruns_;
  }

  std::uint32_t overrun_count() const { return overruns_; }

 private:
  std::uint32_t overruns_ = 0;
};

}  // namespace nanoservo::hal::stm32g4
