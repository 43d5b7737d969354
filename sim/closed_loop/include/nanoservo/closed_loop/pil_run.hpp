#pragma once
// The processor-in-the-loop run itself, compiled unchanged for the host and for the MPS2
// images: the firmware's ServoApp<SimBoard, Format> on the simulated stage, as the host
// simulator runs it, with the paper's indices (Sec. V-B) over the window and an FNV-1a hash of
// every sample's DAC code, encoder count, controller signals and injected test signal (the
// scenario's interference, when the input asks for it). Firmware-clean (no heap, no
// libm): the square root of the L2 index is taken by whoever prints it.
#include <array>
#include <bit>
#include <cstdint>
#include <span>

#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "nanoservo/sim/sim_board.hpp"

namespace nanoservo::pil {

struct PilResult {
  std::uint64_t hash = 14695981039346656037ULL;
  std::int64_t samples = 0;
  std::int64_t window_samples = 0;
  std::int64_t saturated_samples = 0;
  double e_m_nm = 0.0;      // max |r - y_true| over the window
  double sum_e2_um2 = 0.0;  // L2[e] = sqrt(sum / window_samples)
  double sat_u_m_v = 0.0;   // largest excursion of u beyond [sigma1, sigma2]
  std::uint64_t telemetry_hash = 14695981039346656037ULL;  // of the framed telemetry stream
  std::uint64_t telemetry_bytes = 0;
  std::uint32_t status = 0;  // 0 ok, 1 blob rejected, 2 configure rejected, 3 arm refused
  std::uint32_t fault = 0;   // supervisor state at the end (3: fault)
};

inline void hash_word(std::uint64_t& h, std::uint64_t word, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    h ^= (word >> (8 * i)) & 0xFFU;
    h *= 1099511628211ULL;
  }
}

template <class Sample>
std::uint32_t raw_bits(Sample v) {
  if constexpr (std::same_as<Sample, float>) {
    return std::bit_cast<std::uint32_t>(v);
  } else {
    return static_cast<std::uint32_t>(v);
  }
}

template <NumericFormat Format>
using PilApp = app::ServoApp<sim::SimBoard, Format>;

// `stream(bytes)` receives the telemetry frames of each tick as the firmware framed them (the
// target sends them out of a UART, the host only hashes them).
template <NumericFormat Format, class Stream>
PilResult run_pil(const PilInput& in, sim::SimBoard& board, PilApp<Format>& servo,
                  Stream&& stream) {
  std::array<std::byte, 1024> telemetry_buffer{};
  PilResult result;
  const RunParameters& p = in.run;
  app::ServoConfig config;
  config.um_per_count = static_cast<float>(p.um_per_count);
  config.zero_count = 0;
  config.dac_full_scale_v = static_cast<float>(p.dac_full_scale_v);
  config.latch =
      p.latch_next_tick != 0U ? app::LatchTiming::kNextTick : app::LatchTiming::kEndOfStep;
  config.mode = static_cast<AntiwindupMode>(p.mode);
  config.rest_at_measured_position = true;
  config.reference.waveform = reference::Waveform::kSine;
  config.reference.amplitude_um = static_cast<float>(p.reference_amplitude_um);
  config.reference.offset_um = static_cast<float>(p.reference_offset_um);
  config.reference.frequency_hz = static_cast<float>(p.reference_frequency_hz);
  config.reference.phase_rad = static_cast<float>(p.reference_phase_rad);
  config.reference.sample_rate_hz = static_cast<float>(p.sample_rate_hz);
  config.reference.ramp_samples = p.reference_ramp_samples;
  config.injection.shape = static_cast<reference::InjectionShape>(p.injection_shape);
  config.injection.amplitude_v = static_cast<float>(p.injection_amplitude_v);
  config.injection.frequency_hz = static_cast<float>(p.injection_frequency_hz);
  config.injection.width_s = static_cast<float>(p.injection_width_s);
  config.injection.start_s = static_cast<float>(p.injection_start_s);
  if (servo.load_coefficients(std::span<const std::byte>(in.blob, in.blob_size)) !=
      app::AppStatus::kOk) {
    result.status = 1;
    return result;
  }
  if (servo.configure(config) != app::AppStatus::kOk) {
    result.status = 2;
    return result;
  }
  if (!servo.arm()) {
    result.status = 3;
    return result;
  }
  const ControllerScaling scaling = servo.active_coefficients().scaling;
  constexpr double kQ31One = 2147483648.0;
  const bool q31 = std::same_as<Format, Q31>;
  const double position_um_per_unit =
      q31 ? static_cast<double>(scaling.position_full_scale_um) / kQ31One : 1.0;
  const double volts_per_unit =
      q31 ? static_cast<double>(scaling.voltage_full_scale_v) / kQ31One : 1.0;
  const double sigma1 = in.plant.dac.sigma1_v;
  const double sigma2 = in.plant.dac.sigma2_v;
  for (std::int64_t n = 0; n < p.total_samples; ++n) {
    const double y_true_um = (board.plant().position_m() - p.zero_offset_m) * 1e6;
    board.begin_tick();
    servo.on_tick();
    board.end_tick();
    board.set_telemetry_buffer(telemetry_buffer);
    servo.service_telemetry();
    const std::span<const std::byte> frames = board.telemetry().captured();
    for (const std::byte b : frames)
      hash_word(result.telemetry_hash, static_cast<std::uint64_t>(b), 1);
    result.telemetry_bytes += frames.size();
    stream(frames);
    const auto& s = servo.controller().signals();
    const double r_um = static_cast<double>(s.r) * position_um_per_unit;
    const double u_v = static_cast<double>(s.u) * volts_per_unit;
    hash_word(result.hash, board.applied_code(), 4);
    hash_word(result.hash, raw_bits(s.y), 4);
    hash_word(result.hash, raw_bits(s.u_m), 4);
    hash_word(result.hash, raw_bits(s.y_d), 4);
    hash_word(result.hash, raw_bits(s.u_d), 4);
    hash_word(result.hash, raw_bits(servo.last_injection()), 4);
    hash_word(result.hash, std::bit_cast<std::uint64_t>(board.plant().position_m()), 8);
    if (n >= p.window_first && n <= p.window_last) {
      const double e = r_um - y_true_um;
      const double magnitude_nm = (e < 0.0 ? -e : e) * 1e3;
      if (magnitude_nm > result.e_m_nm) result.e_m_nm = magnitude_nm;
      result.sum_e2_um2 += e * e;
      ++result.window_samples;
      double excursion = u_v - sigma2;
      if (sigma1 - u_v > excursion) excursion = sigma1 - u_v;
      if (excursion > 0.0) {
        ++result.saturated_samples;
        if (excursion > result.sat_u_m_v) result.sat_u_m_v = excursion;
      }
    }
    ++result.samples;
  }
  result.fault = static_cast<std::uint32_t>(servo.supervisor().state());
  return result;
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
  text(" window ");
  hex(static_cast<std::uint64_t>(r.window_samples), 8);
  text(" saturated ");
  hex(static_cast<std::uint64_t>(r.saturated_samples), 8);
  text(" e_m_nm ");
  hex(std::bit_cast<std::uint64_t>(r.e_m_nm), 16);
  text(" sum_e2 ");
  hex(std::bit_cast<std::uint64_t>(r.sum_e2_um2), 16);
  text(" sat_u_m ");
  hex(std::bit_cast<std::uint64_t>(r.sat_u_m_v), 16);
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

}  // namespace nanoservo::pil
