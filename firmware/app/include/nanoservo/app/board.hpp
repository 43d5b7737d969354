#pragma once
// The board the servo application needs, as C++20 concepts. The application owns this
// interface and every backend implements it (hal/ for the MCU boards, sim/ for the simulated
// stage): ServoApp is a template over a backend type that satisfies ServoBoard, so each backend
// (host simulation, QEMU mps2, NUCLEO-G474RE) gets its own instantiation with no virtual calls on
// the control path.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

namespace nanoservo::app {

// A DAC whose new code takes effect at the next latch (AD5791: LDAC), so the update instant is
// tied to the control tick and not to when the step happened to finish.
template <class T>
concept DacOutput = requires(T dac, std::uint32_t code) {
  { T::kBits } -> std::convertible_to<unsigned>;
  { dac.write(code) } -> std::same_as<void>;
  { dac.latch() } -> std::same_as<void>;
};

// Quadrature position encoder: a free-running count (wraps at 2^32) and health flags.
struct EncoderSample {
  std::int32_t count = 0;  // position in encoder counts (two's-complement wrap-around)
  bool signal_ok = true;   // false when the encoder reports loss of signal / error input
  bool index_seen = false;
};

template <class T>
concept PositionEncoder = requires(T enc) {
  { enc.read() } -> std::same_as<EncoderSample>;
};

// Periodic control tick with overrun detection: a tick that arrives while the previous step is
// still running is counted, never lost silently.
template <class T>
concept ControlTick = requires(T tick) {
  { tick.overrun_count() } -> std::convertible_to<std::uint32_t>;
  { tick.begin_step() } -> std::same_as<void>;
  { tick.end_step() } -> std::same_as<void>;
};

template <class T>
concept CycleCounter = requires(T counter) {
  { counter.now() } -> std::same_as<std::uint32_t>;
};

template <class T>
concept TelemetrySink = requires(T sink, std::span<const std::byte> bytes) {
  { sink.write(bytes) } -> std::convertible_to<std::size_t>;  // bytes accepted
};

// The board's command link (firmware/link): one byte stream both ways, non-blocking. read()
// returns the bytes received so far (at most into.size()), write() the bytes it accepted,
// which may be fewer than offered; the link runtime keeps the rest and never cuts a frame.
template <class T>
concept LinkPort = requires(T port, std::span<std::byte> into, std::span<const std::byte> bytes) {
  { port.read(into) } -> std::convertible_to<std::size_t>;
  { port.write(bytes) } -> std::convertible_to<std::size_t>;
};

template <class T>
concept DigitalOutput = requires(T pin, bool level) {
  { pin.set(level) } -> std::same_as<void>;
  { pin.toggle() } -> std::same_as<void>;
};

// A complete board: one of each peripheral.
template <class Board>
concept ServoBoard = requires(Board board) {
  requires DacOutput<std::remove_cvref_t<decltype(board.dac())>>;
  requires PositionEncoder<std::remove_cvref_t<decltype(board.encoder())>>;
  requires ControlTick<std::remove_cvref_t<decltype(board.tick())>>;
  requires CycleCounter<std::remove_cvref_t<decltype(board.cycles())>>;
  requires TelemetrySink<std::remove_cvref_t<decltype(board.telemetry())>>;
  requires DigitalOutput<std::remove_cvref_t<decltype(board.timing_pin())>>;
  requires DigitalOutput<std::remove_cvref_t<decltype(board.fault_led())>>;
};

}  // namespace nanoservo::app
