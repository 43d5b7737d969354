#pragma once
// Processor-in-the-loop input: everything the host computed for one closed-loop run (the
// discretized stage, hysteresis, DAC, encoder, the controller blob and the run parameters),
// encoded field by field in little-endian so host (x86-64) and target (ARM) read the same
// values whatever their struct layouts (size_t and alignment differ between them).
// Firmware-clean: no heap, no exceptions; the target decodes it from a semihosting file.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/sim/simulated_plant.hpp"

namespace nanoservo::pil {

inline constexpr std::uint32_t kMagic = 0x4C50534EU;  // "NSPL"
inline constexpr std::uint32_t kVersion = 3;          // 2: test-signal injection, 3: the (31) stage
inline constexpr std::size_t kMaxBlobBytes = 8192;

struct RunParameters {
  std::uint32_t numeric = 0;  // 0 f32, 1 q31
  std::uint32_t mode = 2;     // AntiwindupMode
  std::uint32_t latch_next_tick = 1;
  std::int64_t total_samples = 0;
  std::int64_t window_first = 0;  // paper's indices over [first, last]
  std::int64_t window_last = 0;
  double sample_rate_hz = static_cast<double>(kControlRateHz);
  double um_per_count = 0.0012;
  double dac_full_scale_v = 10.0;
  double zero_offset_m = 0.0;
  double reference_amplitude_um = 50.0;
  double reference_offset_um = 50.0;
  double reference_frequency_hz = 50.0;
  double reference_phase_rad = 0.0;
  std::uint32_t reference_ramp_samples = 0;
  // Test signal added ahead of the controller's saturation (ServoConfig::injection), the
  // scenario's [interference]; shape 0 (reference::InjectionShape::kOff) injects nothing.
  std::uint32_t injection_shape = 0;
  double injection_amplitude_v = 0.0;
  double injection_frequency_hz = 5.0;
  double injection_width_s = 0.004;
  double injection_start_s = 0.0;
};

struct PilInput {
  sim::PlantSetup plant{};  // periodic disturbance tables are not transferred (empty)
  RunParameters run{};
  std::uint32_t blob_size = 0;
  std::byte blob[kMaxBlobBytes]{};
};

class Writer {
 public:
  explicit Writer(std::span<std::byte> out) : out_(out) {}
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) put(static_cast<std::byte>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) put(static_cast<std::byte>(v >> (8 * i)));
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void bytes(std::span<const std::byte> b) {
    for (const std::byte x : b) put(x);
  }
  [[nodiscard]] std::size_t size() const { return n_; }
  [[nodiscard]] bool ok() const { return ok_; }

 private:
  void put(std::byte b) {
    if (n_ < out_.size()) {
      out_[n_++] = b;
    } else {
      ok_ = false;
    }
  }
  std::span<std::byte> out_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

class Reader {
 public:
  explicit Reader(std::span<const std::byte> in) : in_(in) {}
  std::uint32_t u32() {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(get()) << (8 * i);
    return v;
  }
  std::uint64_t u64() {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(get()) << (8 * i);
    return v;
  }
  std::int64_t i64() { return static_cast<std::int64_t>(u64()); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  double f64() { return std::bit_cast<double>(u64()); }
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::size_t remaining() const { return in_.size() - n_; }
  std::byte get() {
    if (n_ < in_.size()) return in_[n_++];
    ok_ = false;
    return std::byte{0};
  }

 private:
  std::span<const std::byte> in_;
  std::size_t n_ = 0;
  bool ok_ = true;
};

template <class Stream, class Input>
void transfer(Stream& s, Input& in) {
  // One list of fields for both directions: Writer reads them, Reader assigns them.
  auto d = [&s](auto& field) {
    if constexpr (std::same_as<Stream, Writer>) {
      if constexpr (std::same_as<std::remove_cvref_t<decltype(field)>, double>)
        s.f64(field);
      else if constexpr (std::same_as<std::remove_cvref_t<decltype(field)>, std::int64_t>)
        s.i64(field);
      else if constexpr (std::same_as<std::remove_cvref_t<decltype(field)>, std::int32_t>)
        s.i32(field);
      else if constexpr (std::same_as<std::remove_cvref_t<decltype(field)>, bool>)
        s.u32(field ? 1U : 0U);
      else
        s.u32(static_cast<std::uint32_t>(field));
    } else {
      using T = std::remove_cvref_t<decltype(field)>;
      if constexpr (std::same_as<T, double>)
        field = s.f64();
      else if constexpr (std::same_as<T, std::int64_t>)
        field = s.i64();
      else if constexpr (std::same_as<T, std::int32_t>)
        field = s.i32();
      else if constexpr (std::same_as<T, bool>)
        field = s.u32() != 0U;
      else
        field = static_cast<T>(s.u32());
    }
  };
  auto& p = in.plant;
  for (auto& row : p.matrices.phi)
    for (auto& v : row) d(v);
  for (auto& v : p.matrices.gamma_v) d(v);
  for (auto& v : p.matrices.mech_from_held_vp) d(v);
  for (auto& term : p.matrices.slope_series)
    for (auto& v : term) d(v);
  for (auto& row : p.matrices.a)
    for (auto& v : row) d(v);
  for (auto& v : p.matrices.b) d(v);
  d(p.matrices.sub_steps);
  d(p.matrices.sample_time_s);
  d(p.hysteresis.enabled);
  d(p.hysteresis.a);
  d(p.hysteresis.b);
  d(p.hysteresis.gamma);
  d(p.hysteresis.max_piece_v);
  d(p.hysteresis.max_pieces);
  for (auto& v : p.initial.x) d(v);
  d(p.initial.h);
  d(p.dac.bits);
  d(p.dac.span_v);
  d(p.dac.sigma1_v);
  d(p.dac.sigma2_v);
  d(p.encoder.resolution_m);
  d(p.encoder.noise_rms_m);
  if constexpr (std::same_as<Stream, Writer>) {
    s.u64(p.encoder.noise_seed);
  } else {
    p.encoder.noise_seed = s.u64();
  }
  d(p.encoder.zero_offset_m);
  d(p.encoder.jump_at_sample);
  d(p.encoder.jump_counts);
  d(p.encoder.lost_from_sample);
  d(p.encoder.lost_samples);
  auto& r = in.run;
  d(r.numeric);
  d(r.mode);
  d(r.latch_next_tick);
  d(r.total_samples);
  d(r.window_first);
  d(r.window_last);
  d(r.sample_rate_hz);
  d(r.um_per_count);
  d(r.dac_full_scale_v);
  d(r.zero_offset_m);
  d(r.reference_amplitude_um);
  d(r.reference_offset_um);
  d(r.reference_frequency_hz);
  d(r.reference_phase_rad);
  d(r.reference_ramp_samples);
  d(r.injection_shape);
  d(r.injection_amplitude_v);
  d(r.injection_frequency_hz);
  d(r.injection_width_s);
  d(r.injection_start_s);
  d(in.blob_size);
}

// Returns the encoded size, 0 if `out` is too small.
inline std::size_t encode(const PilInput& input, std::span<std::byte> out) {
  Writer w(out);
  w.u32(kMagic);
  w.u32(kVersion);
  PilInput copy = input;  // transfer() takes a mutable reference for both directions
  transfer(w, copy);
  w.bytes(std::span<const std::byte>(input.blob, input.blob_size));
  return w.ok() ? w.size() : 0U;
}

// False (and `input` unspecified) on a bad magic, version or a truncated stream.
inline bool decode(std::span<const std::byte> bytes, PilInput& input) {
  Reader r(bytes);
  if (r.u32() != kMagic || r.u32() != kVersion) return false;
  transfer(r, input);
  if (!r.ok() || input.blob_size > kMaxBlobBytes || r.remaining() != input.blob_size) return false;
  for (std::uint32_t i = 0; i < input.blob_size; ++i) input.blob[i] = r.get();
  return r.ok();
}

}  // namespace nanoservo::pil
