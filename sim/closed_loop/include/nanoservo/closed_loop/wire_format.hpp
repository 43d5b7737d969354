#pragma once
// The run's description (loop_input.hpp) as bytes, for the processor-in-the-loop target:
// encoded field by field in little-endian so host (x86-64) and target (ARM) read the same
// values whatever their struct layouts (size_t and alignment differ between them).
// Firmware-clean: no heap, no exceptions; the target decodes it from a semihosting file.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include "nanoservo/closed_loop/loop_input.hpp"

namespace nanoservo::closed_loop {

inline constexpr std::uint32_t kMagic = 0x4C50534EU;  // "NSPL"
// 2: test-signal injection, 3: the (31) stage, 4: the whole LoopInput (supervisor limits,
// encoder faults, the DAC latching as `nanoservo sim` runs it)
inline constexpr std::uint32_t kVersion = 5;
// The largest encoding: the blob and room for the fields (under 1 KB).
inline constexpr std::size_t kMaxEncodedBytes = blob::kMaxBlobBytes + 4096;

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

// One field in either direction: a Writer reads it, a Reader assigns it.
template <class Stream>
class Field {
 public:
  explicit Field(Stream& s) : s_(s) {}
  template <class T>
  void operator()(T& field) {
    if constexpr (std::same_as<Stream, Writer>) {
      if constexpr (std::same_as<T, double>)
        s_.f64(field);
      else if constexpr (std::same_as<T, std::uint64_t>)
        s_.u64(field);
      else if constexpr (std::same_as<T, std::int64_t>)
        s_.i64(field);
      else if constexpr (std::same_as<T, std::int32_t>)
        s_.i32(field);
      else if constexpr (std::same_as<T, bool>)
        s_.u32(field ? 1U : 0U);
      else
        s_.u32(static_cast<std::uint32_t>(field));
    } else {
      if constexpr (std::same_as<T, double>)
        field = s_.f64();
      else if constexpr (std::same_as<T, std::uint64_t>)
        field = s_.u64();
      else if constexpr (std::same_as<T, std::int64_t>)
        field = s_.i64();
      else if constexpr (std::same_as<T, std::int32_t>)
        field = s_.i32();
      else if constexpr (std::same_as<T, bool>)
        field = s_.u32() != 0U;
      else
        field = static_cast<T>(s_.u32());
    }
  }

 private:
  Stream& s_;
};

template <class F>
void transfer_stage(F& d, LoopStage& st) {
  for (auto& row : st.matrices.phi)
    for (auto& v : row) d(v);
  for (auto& v : st.matrices.gamma_v) d(v);
  for (auto& v : st.matrices.mech_from_held_vp) d(v);
  for (auto& term : st.matrices.slope_series)
    for (auto& v : term) d(v);
  for (auto& row : st.matrices.a)
    for (auto& v : row) d(v);
  for (auto& v : st.matrices.b) d(v);
  d(st.matrices.sub_steps);
  d(st.matrices.sample_time_s);
  d(st.hysteresis.enabled);
  d(st.hysteresis.a);
  d(st.hysteresis.b);
  d(st.hysteresis.gamma);
  d(st.hysteresis.max_piece_v);
  d(st.hysteresis.max_pieces);
  for (auto& v : st.initial.x) d(v);
  d(st.initial.h);
}

template <class F>
void transfer_actuator_and_sensor(F& d, LoopActuator& act, LoopSensor& sensor) {
  d(act.dac.bits);
  d(act.dac.span_v);
  d(act.dac.sigma1_v);
  d(act.dac.sigma2_v);
  d(act.computation_delay);
  sim::EncoderParameters& enc = sensor.encoder;
  d(enc.resolution_m);
  d(enc.noise_rms_m);
  d(enc.noise_seed);
  d(enc.zero_offset_m);
  d(enc.jump_at_sample);
  d(enc.jump_counts);
  d(enc.lost_from_sample);
  d(enc.lost_samples);
  d(sensor.um_per_count);
}

template <class F>
void transfer_firmware_config(F& d, LoopInput& in) {
  LoopReference& ref = in.reference;
  d(ref.amplitude_um);
  d(ref.offset_um);
  d(ref.frequency_hz);
  d(ref.phase_rad);
  d(ref.ramp_samples);
  d(ref.waveform);
  d(ref.turnaround_fraction);
  LoopInjection& inj = in.injection;
  d(inj.shape);
  d(inj.amplitude_v);
  d(inj.frequency_hz);
  d(inj.width_s);
  d(inj.start_s);
  supervisor::SupervisorConfig& sup = in.supervisor;
  d(sup.max_encoder_step_counts);
  d(sup.travel_min_counts);
  d(sup.travel_max_counts);
  d(sup.saturation_threshold);
  d(sup.arming_samples);
  d(sup.fault_ramp_samples);
  d(sup.safe_dac_code);
  d(sup.dac_max_code);
}

// Every field of LoopInput but the blob's bytes, in one order for both directions.
template <class Stream>
void transfer(Stream& s, LoopInput& in) {
  Field<Stream> d(s);
  d(in.run.numeric);
  d(in.run.mode);
  d(in.run.sample_rate_hz);
  d(in.run.total_samples);
  d(in.run.window_first);
  d(in.run.window_last);
  transfer_stage(d, in.stage);
  transfer_actuator_and_sensor(d, in.actuator, in.sensor);
  transfer_firmware_config(d, in);
  d(in.blob_size);
}

// Returns the encoded size, 0 if `out` is too small.
inline std::size_t encode(const LoopInput& input, std::span<std::byte> out) {
  Writer w(out);
  w.u32(kMagic);
  w.u32(kVersion);
  LoopInput copy = input;  // transfer() takes a mutable reference for both directions
  transfer(w, copy);
  w.bytes(std::span<const std::byte>(input.blob, input.blob_size));
  return w.ok() ? w.size() : 0U;
}

// False (and `input` unspecified) on a bad magic, version or a truncated stream.
inline bool decode(std::span<const std::byte> bytes, LoopInput& input) {
  Reader r(bytes);
  if (r.u32() != kMagic || r.u32() != kVersion) return false;
  transfer(r, input);
  if (!r.ok() || input.blob_size > blob::kMaxBlobBytes || r.remaining() != input.blob_size)
    return false;
  for (std::uint32_t i = 0; i < input.blob_size; ++i) input.blob[i] = r.get();
  return r.ok();
}

}  // namespace nanoservo::closed_loop
