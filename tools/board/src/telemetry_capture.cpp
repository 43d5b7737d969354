#include "nanoservo/board/telemetry_capture.hpp"

#include <array>

namespace nanoservo::board {
namespace {

using Clock = std::chrono::steady_clock;

class Recorder {
 public:
  Recorder(const CaptureSettings& settings, CaptureResult& result)
      : settings_(settings), result_(result) {}

  void operator()(const telemetry::DecodedFrame& frame) {
    if (frame.numeric == telemetry::NumericTag::kQ31 && !settings_.q31_scaling_known) {
      throw CaptureError(
          "the board sends q31 telemetry: its values are fractions of the running controller's "
          "full scales; give the controller (--controller DIR) to read them");
    }
    // The index wraps at 2^32: the difference to the previous record, taken modulo 2^32, is
    // the step forward.
    const auto index = static_cast<std::uint32_t>(frame.sample_index);
    std::int64_t sample = index;
    if (!result_.records.empty()) {
      const std::int64_t previous = result_.records.back().sample;
      sample = previous + static_cast<std::uint32_t>(index - static_cast<std::uint32_t>(previous));
    }
    result_.records.push_back({sample, frame});
  }

 private:
  const CaptureSettings& settings_;
  CaptureResult& result_;
};

// The counts of a stream read before the capture, taken off (device_overflow is the latest
// report, not a count).
telemetry::DecoderStats since(const telemetry::DecoderStats& now,
                              const telemetry::DecoderStats& before) {
  telemetry::DecoderStats d = now;
  d.frames_ok -= before.frames_ok;
  d.bad_cobs -= before.bad_cobs;
  d.bad_crc -= before.bad_crc;
  d.bad_format -= before.bad_format;
  d.oversized -= before.oversized;
  d.empty -= before.empty;
  d.missing_records -= before.missing_records;
  return d;
}

CaptureProgress progress_of(const CaptureResult& r, const LinkStream& stream,
                            const telemetry::DecoderStats& before, std::uint64_t oversized_before,
                            double elapsed_s) {
  const telemetry::DecoderStats d = since(stream.telemetry_stats(), before);
  CaptureProgress p;
  p.elapsed_s = elapsed_s;
  p.frames = r.records.size();
  p.lost = d.missing_records;
  p.bad = bad_frames(d) + stream.split_stats().oversized - oversized_before;
  return p;
}

}  // namespace

std::uint64_t bad_frames(const telemetry::DecoderStats& s) {
  return std::uint64_t{s.bad_cobs} + s.bad_crc + s.bad_format + s.oversized;
}

CaptureResult capture_telemetry(SerialPort& port, const CaptureSettings& settings) {
  LinkStream stream(nullptr, nullptr);
  return capture_telemetry(port, stream, settings);
}

CaptureResult capture_telemetry(SerialPort& port, LinkStream& stream,
                                const CaptureSettings& settings) {
  CaptureResult result;
  const telemetry::DecoderStats before = stream.telemetry_stats();
  const SplitStats split_before = stream.split_stats();
  stream.set_on_telemetry(Recorder(settings, result));
  stream.set_on_other_frame(settings.on_other_frame);
  struct Restore {
    LinkStream& s;
    ~Restore() {
      s.set_on_telemetry(nullptr);
      s.set_on_other_frame(nullptr);
    }
  } restore{stream};
  const Clock::time_point start = Clock::now();
  const Clock::time_point end = start + settings.duration;
  Clock::time_point next_progress = start + settings.progress_interval;
  auto seconds_since_start = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  auto reached = [&] {
    return settings.until_sample && !result.records.empty() &&
           result.records.back().sample >= *settings.until_sample;
  };
  std::array<std::byte, 4096> buffer{};
  for (Clock::time_point now = start; now < end && !reached(); now = Clock::now()) {
    if (settings.should_stop && settings.should_stop()) {
      result.interrupted = true;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now);
    const std::size_t n = port.read(buffer, std::min(left, std::chrono::milliseconds(50)));
    result.bytes += n;
    stream.feed(std::span<const std::byte>(buffer.data(), n));
    if (settings.between_reads) settings.between_reads(result);
    if (settings.on_progress && Clock::now() >= next_progress) {
      settings.on_progress(
          progress_of(result, stream, before, split_before.oversized, seconds_since_start()));
      next_progress += settings.progress_interval;
    }
  }
  result.reached_until_sample = reached();
  result.wall_s = seconds_since_start();
  result.decoder = since(stream.telemetry_stats(), before);
  result.split = stream.split_stats();
  result.split.other_frames -= split_before.other_frames;
  result.split.oversized -= split_before.oversized;
  if (settings.on_progress)
    settings.on_progress(
        progress_of(result, stream, before, split_before.oversized, result.wall_s));
  return result;
}

}  // namespace nanoservo::board
