#pragma once
// The processor-in-the-loop run, compiled unchanged for the host and for the MPS2 images: the
// closed loop (closed_loop.hpp) as `nanoservo sim` steps it, with the same indices (Sec. V-B),
// plus an FNV-1a hash of every sample's DAC code, encoder count, controller signals, injected
// test signal (the scenario's interference, when the input asks for it) and plant position,
// and of the firmware's framed telemetry. Firmware-clean (no heap, no libm): the square root
// of the L2 index is taken by whoever prints it.
#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <new>
#include <span>

#include "nanoservo/closed_loop/closed_loop.hpp"
#include "nanoservo/closed_loop/loop_input.hpp"
#include "nanoservo/closed_loop/loop_metrics.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/hal/float_environment.hpp"
#include "nanoservo/sim/sim_board.hpp"
#include "nanoservo/telemetry/record.hpp"

namespace nanoservo::closed_loop {

struct PilResult {
  std::uint64_t hash = 14695981039346656037ULL;
  std::int64_t samples = 0;
  WindowIndices window{};
  std::uint64_t telemetry_hash = 14695981039346656037ULL;  // of the framed telemetry stream
  std::uint64_t telemetry_bytes = 0;
  std::uint32_t status = 0;  // StartStep: 0 ran, 1 blob rejected, 2 configure rejected, 3 arm
  std::uint32_t fault = 0;   // supervisor state at the end (3: fault)
};

inline void hash_word(std::uint64_t& h, std::uint64_t word, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    h ^= (word >> (8 * i)) & 0xFFU;
    h *= 1099511628211ULL;
  }
}

// `stream(bytes)` receives the telemetry frames of each tick as the firmware framed them (the
// target sends them out of a UART, the host only hashes them).
template <NumericFormat Format, class App, class Stream>
PilResult run_pil(const LoopInput& in, sim::SimBoard& board, App& servo, Stream&& stream) {
  PilResult result;
  const StartResult started = start_loop(in, servo);
  if (started.step != StartStep::kStarted) {
    result.status = static_cast<std::uint32_t>(started.step);
    return result;
  }
  std::array<std::byte, 1024> telemetry_buffer{};
  const LoopOutcome outcome = step_loop<Format>(in, board, servo, [&](const LoopSample&) {
    board.set_telemetry_buffer(telemetry_buffer);
    servo.service_telemetry();
    const std::span<const std::byte> frames = board.telemetry().captured();
    for (const std::byte b : frames)
      hash_word(result.telemetry_hash, static_cast<std::uint64_t>(b), 1);
    result.telemetry_bytes += frames.size();
    stream(frames);
    const auto& s = servo.controller().signals();
    hash_word(result.hash, board.applied_code(), 4);
    hash_word(result.hash, telemetry::raw_bits(s.y), 4);
    hash_word(result.hash, telemetry::raw_bits(s.u_m), 4);
    hash_word(result.hash, telemetry::raw_bits(s.y_d), 4);
    hash_word(result.hash, telemetry::raw_bits(s.u_d), 4);
    hash_word(result.hash, telemetry::raw_bits(servo.last_injection()), 4);
    hash_word(result.hash, std::bit_cast<std::uint64_t>(board.plant().position_m()), 8);
    return true;
  });
  result.samples = outcome.samples;
  result.window = outcome.window;
  result.fault = static_cast<std::uint32_t>(servo.supervisor().state());
  return result;
}

// Everything one run needs, for a target without heap (static there, on the heap on the
// host): the decoded input, the board and the app of either format.
struct PilStorage {
  LoopInput input{};
  alignas(sim::SimBoard) std::byte board[sizeof(sim::SimBoard)];
  alignas(LoopApp<F32>) alignas(
      LoopApp<Q31>) std::byte app[std::max(sizeof(LoopApp<F32>), sizeof(LoopApp<Q31>))];
};

template <NumericFormat Format, class Stream>
PilResult run_stored(PilStorage& storage, hal::Underflow underflow, Stream&& stream) {
  auto* board = new (storage.board)
      sim::SimBoard(plant_setup(storage.input), false, underflow, dac_latch(storage.input));
  auto* servo = new (storage.app) LoopApp<Format>(*board);
  const PilResult result = run_pil<Format>(storage.input, *board, *servo, stream);
  servo->~LoopApp<Format>();
  board->~SimBoard();  // gives the thread its float environment back (sim_board.hpp)
  return result;
}

// The run of a decoded input (wire_format.hpp) as the target image does it, in the float
// environment `underflow` (on the MCU the start-up code's, whatever is passed).
template <class Stream>
PilResult run_decoded(PilStorage& storage, hal::Underflow underflow, Stream&& stream) {
  if (storage.input.run.numeric == LoopNumeric::kQ31) {
    return run_stored<Q31>(storage, underflow, stream);
  }
  return run_stored<F32>(storage, underflow, stream);
}

// One text line, identical on host and target: exact bit patterns, no printf.
inline std::size_t format_result(const char* label, const PilResult& r, char* out,
                                 std::size_t size) {
  std::size_t n = 0;
  auto put = [&](char c) {
    if (n + 1 < size) out[n++] = c;
  };
  auto text = [&](const char* t) {
    while (*t != '\0') put(*t++);
  };
  auto hex = [&](std::uint64_t v, int digits) {
    for (int i = digits - 1; i >= 0; --i) {
      const auto nibble = static_cast<unsigned>((v >> (4 * i)) & 0xFU);
      put(static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10));
    }
  };
  text(label);
  text(" hash ");
  hex(r.hash, 16);
  text(" samples ");
  hex(static_cast<std::uint64_t>(r.samples), 8);
  const WindowIndices& w = r.window;
  text(" window ");
  hex(static_cast<std::uint64_t>(w.window_samples), 8);
  text(" saturated ");
  hex(static_cast<std::uint64_t>(w.saturated_samples), 8);
  text(" low ");
  hex(static_cast<std::uint64_t>(w.clipped_low_samples), 8);
  text(" e_m_nm ");
  hex(std::bit_cast<std::uint64_t>(w.e_m_nm), 16);
  text(" at ");
  hex(static_cast<std::uint64_t>(w.e_m_sample), 8);
  text(" r ");
  hex(std::bit_cast<std::uint64_t>(w.e_m_r_um), 16);
  text(" e ");
  hex(std::bit_cast<std::uint64_t>(w.e_m_signed_nm), 16);
  text(" measured ");
  hex(std::bit_cast<std::uint64_t>(w.measured_e_m_nm), 16);
  text(" sum_e2 ");
  hex(std::bit_cast<std::uint64_t>(w.sum_e2_um2), 16);
  text(" sat_u_m ");
  hex(std::bit_cast<std::uint64_t>(w.sat_u_m_v), 16);
  text(" u ");
  hex(std::bit_cast<std::uint64_t>(w.u_min_v), 16);
  put(' ');
  hex(std::bit_cast<std::uint64_t>(w.u_max_v), 16);
  text(" telemetry ");
  hex(r.telemetry_hash, 16);
  text(" bytes ");
  hex(r.telemetry_bytes, 8);
  text(" status ");
  hex(r.status, 1);
  text(" state ");
  hex(r.fault, 1);
  text("\n");
  out[n] = '\0';
  return n;
}

}  // namespace nanoservo::closed_loop
