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

CaptureProgress progress_of(const CaptureResult& r, const LinkStream& stream, double elapsed_s) {
  CaptureProgress p;
  p.elapsed_s = elapsed_s;
  p.frames = r.records.size();
  p.lost = stream.telemetry_stats().missing_records;
  p.bad = bad_frames(stream.telemetry_stats()) + stream.split_stats().oversized;
  return p;
}

}  // namespace

std::uint64_t bad_frames(const telemetry::DecoderStats& s) {
  return std::uint64_t{s.bad_cobs} + s.bad_crc + s.bad_format + s.oversized;
}

CaptureResult capture_telemetry(SerialPort& port, const CaptureSettings& settings) {
  CaptureResult result;
  LinkStream stream(Recorder(settings, result), settings.on_other_frame);
  const Clock::time_point start = Clock::now();
  const Clock::time_point end = start + settings.duration;
  Clock::time_point next_progress = start + settings.progress_interval;
  auto seconds_since_start = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  std::array<std::byte, 4096> buffer{};
  for (Clock::time_point now = start; now < end; now = Clock::now()) {
    if (settings.should_stop && settings.should_stop()) {
      result.interrupted = true;
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - now);
    const std::size_t n = port.read(buffer, std::min(left, std::chrono::milliseconds(50)));
    result.bytes += n;
    stream.feed(std::span<const std::byte>(buffer.data(), n));
    if (settings.on_progress && Clock::now() >= next_progress) {
      settings.on_progress(progress_of(result, stream, seconds_since_start()));
      next_progress += settings.progress_interval;
    }
  }
  result.wall_s = seconds_since_start();
  result.decoder = stream.telemetry_stats();
  result.split = stream.split_stats();
  if (settings.on_progress) settings.on_progress(progress_of(result, stream, result.wall_s));
  return result;
}

}  // namespace nanoservo::board
