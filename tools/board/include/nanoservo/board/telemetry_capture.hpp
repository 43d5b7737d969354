#pragma once
// Listening to a board: the telemetry records of its byte stream, for a number of seconds, kept
// as the device sent them (frames of other types go to a callback: the command layer's
// responses interleave with telemetry on the one stream). Lost records are counted, never filled
// in: the firmware's decoder counts the records missing between good frames from their sample
// indices (firmware/telemetry/README.md), and the capture says how many there were.
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/board/link_stream.hpp"
#include "nanoservo/board/serial_port.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"

namespace nanoservo::board {

// A capture that cannot go on (Q31 telemetry without the full scales to read it).
class CaptureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One good frame, with its sample index unwrapped (the frame's u32 wraps after 2^32 samples).
struct CapturedRecord {
  std::int64_t sample = 0;
  telemetry::DecodedFrame frame{};
};

struct CaptureProgress {
  double elapsed_s = 0.0;
  std::uint64_t frames = 0;
  std::uint64_t lost = 0;  // records missing between good frames
  std::uint64_t bad = 0;   // frames rejected by the decoder (COBS, CRC, format, oversized)
};

struct CaptureResult;

struct CaptureSettings {
  std::chrono::milliseconds duration{1000};
  // Q31 frames carry fractions of the running coefficients' full scales: refused at the first
  // such frame unless they are known (controller.bin, or the board's own report).
  bool q31_scaling_known = false;
  std::function<void(std::span<const std::byte>)> on_other_frame;
  std::function<void(const CaptureProgress&)> on_progress;  // about 4 times a second
  std::chrono::milliseconds progress_interval{250};
  // Polled between reads: true ends the capture early (SIGINT), as interrupted.
  std::function<bool()> should_stop;
  // Called between reads, at least every 50 ms: the session's keepalive (board_session.hpp).
  std::function<void(const CaptureResult&)> between_reads;
  // Ends the capture once a record at or past this sample has arrived (`duration` is then the
  // wall-clock limit; reached_until_sample says whether it got there).
  std::optional<std::int64_t> until_sample;
};

struct CaptureResult {
  std::vector<CapturedRecord> records;
  telemetry::DecoderStats decoder{};
  SplitStats split{};
  double wall_s = 0.0;
  std::uint64_t bytes = 0;
  bool interrupted = false;  // should_stop() ended it before the duration
  bool reached_until_sample = false;
};

// Reads `port` for settings.duration. Throws PortLost (the device went away: the capture is
// incomplete and its caller writes nothing) and CaptureError.
CaptureResult capture_telemetry(SerialPort& port, const CaptureSettings& settings);
// The same on a stream a session has read from before: its callbacks are the capture's until it
// returns (then unset), and the decoder's counts are the capture's own (the difference).
CaptureResult capture_telemetry(SerialPort& port, LinkStream& stream,
                                const CaptureSettings& settings);

// Frames rejected by the decoder, whatever the reason.
std::uint64_t bad_frames(const telemetry::DecoderStats& s);

}  // namespace nanoservo::board
