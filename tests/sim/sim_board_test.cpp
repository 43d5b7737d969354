// SimBoard with its LDAC at the tick (DacLatch::kAtTick) steps the plant in begin_tick() and takes
// the next encoder reading right after it (sim_board.hpp). The firmware that latches at the start
// of its step (ServoApp's kNextTick) must see exactly what it saw when the plant stepped at
// end_tick(): the same readings, the same code driving each period and the same plant samples,
// bit for bit, with and without the board's computation delay. The default board (kByFirmware)
// is checked against the same reference for every latch timing.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "nanoservo/sim/plant_setup.hpp"
#include "nanoservo/sim/sim_board.hpp"

namespace nanoservo::sim {
namespace {

enum class Latch { kAtStart, kAtEnd, kNever };

// The paper stage with hysteresis and sensor noise, so the readings depend on the noise draws.
PlantSetup noisy_paper_stage() {
  return homed_identified_stage(hysteresis_preset("paper"), 5e-5, 4);
}

// A 50 Hz full-stroke drive with a step halfway (the step takes the sub-step path).
std::uint32_t code_at(int n) {
  const double v =
      3.41 * (1.0 - std::cos(2.0 * std::numbers::pi * n / 400.0)) + (n > 600 ? 1.5 : 0);
  return static_cast<std::uint32_t>(std::lround(v / 10.0 * 1048575.0));
}

void expect_same_as_stepping_at_end_tick(DacLatch board_latch, bool computation_delay,
                                         Latch latch) {
  const PlantSetup setup = noisy_paper_stage();
  // The former SimBoard: reading at begin_tick, plant stepped at end_tick with the code latched
  // last (computation delay: the code latched in the tick before).
  SimulatedPlant reference(setup);
  std::uint32_t pending = 0;
  std::uint32_t latched = 0;
  std::uint32_t previous_latched = 0;
  SimBoard board(setup, computation_delay, hal::kFirmwareUnderflow, board_latch);
  for (int n = 0; n < 1200; ++n) {
    const app::EncoderSample expected = reference.read_encoder();
    if (latch == Latch::kAtStart) latched = pending;
    pending = code_at(n);
    if (latch == Latch::kAtEnd) latched = pending;
    const std::uint32_t code = computation_delay ? previous_latched : latched;
    previous_latched = latched;
    reference.advance(code);

    board.begin_tick();
    const app::EncoderSample read = board.encoder().read();
    if (latch == Latch::kAtStart) board.dac().latch();
    board.dac().write(code_at(n));
    if (latch == Latch::kAtEnd) board.dac().latch();
    board.end_tick();

    ASSERT_EQ(read.count, expected.count) << "sample " << n;
    ASSERT_EQ(read.signal_ok, expected.signal_ok) << "sample " << n;
    ASSERT_EQ(board.applied_code(), code) << "sample " << n;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(board.plant().position_m()),
              std::bit_cast<std::uint64_t>(reference.position_m()))
        << "sample " << n;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(board.plant().last().hysteresis_v),
              std::bit_cast<std::uint64_t>(reference.last().hysteresis_v))
        << "sample " << n;
  }
  // Both stage paths were exercised (the plant sees only code 0 when nothing is latched).
  if (latch != Latch::kNever) {
    EXPECT_GT(board.plant().stage().sub_step_samples(), 0);
  }
}

TEST(SimBoard, LdacAtTheTickGivesTheEndOfTickResults) {
  expect_same_as_stepping_at_end_tick(DacLatch::kAtTick, false, Latch::kAtStart);
  expect_same_as_stepping_at_end_tick(DacLatch::kAtTick, true, Latch::kAtStart);
}

TEST(SimBoard, FirmwareLatchStepsAtEndTickForEveryLatchTiming) {
  for (const bool delay : {false, true}) {
    for (const Latch latch : {Latch::kAtStart, Latch::kAtEnd, Latch::kNever}) {
      expect_same_as_stepping_at_end_tick(DacLatch::kByFirmware, delay, latch);
    }
  }
}

}  // namespace
}  // namespace nanoservo::sim
