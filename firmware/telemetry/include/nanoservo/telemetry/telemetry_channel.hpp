#pragma once
// The telemetry path between the control ISR and a byte sink.
//   producer (ISR):   offer(record) once per sample; every `decimation`-th sample is pushed
//                     into the SPSC ring, or counted as an overflow if the ring is full.
//   consumer (main):  service(sink) pops records, frames them (record.hpp: COBS + CRC-32) and
//                     writes them to the sink; a frame the sink only partly accepts is kept
//                     and continued on the next call, so no frame is ever cut.
// Overflow is never silent: every frame carries the cumulative overflow count, and the sample
// index in each frame lets the host see exactly which samples are missing.
// The channel mask and decimation are set between samples (configure()).
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/telemetry/record.hpp"
#include "nanoservo/telemetry/spsc_ring.hpp"

namespace nanoservo::telemetry {

struct TelemetryConfig {
  std::uint16_t channel_mask = kLoopSignalsMask;
  std::uint32_t decimation = 20;  // one record every 20 samples: 1 kHz at 20 kHz
  bool enabled = true;
};

template <std::size_t Capacity = 64>
class TelemetryChannel {
 public:
  explicit TelemetryChannel(NumericTag numeric = NumericTag::kF32) : numeric_(numeric) {}

  // Between samples. decimation 0 is treated as 1.
  void configure(const TelemetryConfig& config) {
    config_ = config;
    if (config_.decimation == 0) config_.decimation = 1;
    countdown_ = 0;
  }

  // Producer (ISR). Constant time: one compare, and a copy when a record is due.
  void offer(const Record& record) {
    if (take_due()) push(record);
  }

  // Producer (ISR): offer(record) for a record that fill(Record&) writes, called only on a
  // sample whose record is due (one in `decimation`), so the others do not assemble a record
  // that would be dropped.
  template <class Fill>
  void offer_filled(Fill&& fill) {
    if (!take_due()) return;
    Record record;
    fill(record);
    push(record);
  }

  // Consumer: frames one record into `out`; 0 if the ring is empty or `out` is too small.
  std::size_t encode_next(std::span<std::byte> out) {
    if (out.size() < kMaxFrameBytes) return 0;
    Record record;
    if (!ring_.pop(record)) return 0;
    // The frame says how many samples lie between records: the decoder's missing-record count
    // relies on it (README.md, frame header offset 24).
    const FrameMeta meta{numeric_, config_.channel_mask, overflow_.load(std::memory_order_acquire),
                         config_.decimation};
    return encode_frame(record, meta, out);
  }

  // Consumer: moves as many frames as the sink accepts, at most `max_frames` new ones.
  // Sink: anything with write(std::span<const std::byte>) -> bytes accepted (app::TelemetrySink).
  template <class Sink>
  std::size_t service(Sink& sink, std::size_t max_frames = 8) {
    std::size_t frames = 0;
    while (true) {
      if (pending_offset_ < pending_size_) {
        const std::span<const std::byte> rest(pending_.data() + pending_offset_,
                                              pending_size_ - pending_offset_);
        const std::size_t accepted = static_cast<std::size_t>(sink.write(rest));
        pending_offset_ += accepted < rest.size() ? accepted : rest.size();
        if (pending_offset_ < pending_size_) return frames;  // sink busy: continue next time
        ++frames_sent_;
      }
      if (frames >= max_frames) return frames;
      pending_size_ = encode_next(pending_);
      pending_offset_ = 0;
      if (pending_size_ == 0) return frames;
      ++frames;
    }
  }

  std::uint32_t overflow_count() const { return overflow_.load(std::memory_order_acquire); }
  std::uint32_t pushed_count() const { return pushed_.load(std::memory_order_acquire); }
  std::uint32_t frames_sent() const { return frames_sent_; }
  std::size_t queued() const { return ring_.size(); }
  const TelemetryConfig& config() const { return config_; }

 private:
  // Advances the decimation countdown; true when this sample's record is due.
  // The countdown first: it is non-zero on all but one sample in `decimation`. Disabled, it
  // stays 0 (configure() zeroes it and nothing below runs), so the order changes no result.
  bool take_due() {
    if (countdown_ != 0) {
      --countdown_;
      return false;
    }
    if (!config_.enabled) return false;
    countdown_ = config_.decimation - 1U;
    return true;
  }

  void push(const Record& record) {
    if (!ring_.push(record)) {
      overflow_.store(overflow_.load(std::memory_order_relaxed) + 1U, std::memory_order_release);
    } else {
      pushed_.store(pushed_.load(std::memory_order_relaxed) + 1U, std::memory_order_release);
    }
  }

  SpscRing<Record, Capacity> ring_{};
  TelemetryConfig config_{};
  NumericTag numeric_;
  std::uint32_t countdown_ = 0;
  std::atomic<std::uint32_t> overflow_{0};  // written by the producer only
  std::atomic<std::uint32_t> pushed_{0};    // written by the producer only
  std::array<std::byte, kMaxFrameBytes> pending_{};
  std::size_t pending_size_ = 0;
  std::size_t pending_offset_ = 0;
  std::uint32_t frames_sent_ = 0;
};

}  // namespace nanoservo::telemetry
