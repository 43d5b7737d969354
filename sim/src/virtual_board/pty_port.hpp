#pragma once
// The virtual board's serial link: the master side of a pseudo-terminal, whose slave path any
// serial tool opens as it would open /dev/ttyACM0 (`nanoservo board --port PATH`, screen,
// picocom). It has the board link's port shape (app::LinkPort: non-blocking read and write,
// the bytes moved so far), so the firmware's link runtime serves it as it serves a UART.
//
// No client connected (nobody has the slave open), the port behaves as a UART with nothing on
// the line: every byte written is accepted and goes nowhere. A pty would queue ~14 KB for the
// next client instead, who would then read old frames followed by a gap of "missing" records.
// With a client, write() takes what the pty accepts: a client that does not keep up slows the
// board's telemetry, whose ring then counts the records it drops (firmware/telemetry/README.md).
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace nanoservo::sim {

class PtyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PtyPort {
 public:
  // Opens a new pty pair, raw 8N1. Throws PtyError.
  PtyPort();
  PtyPort(const PtyPort&) = delete;
  PtyPort& operator=(const PtyPort&) = delete;
  ~PtyPort();

  // LinkPort: non-blocking; the bytes received so far, the bytes accepted.
  std::size_t read(std::span<std::byte> into);
  std::size_t write(std::span<const std::byte> bytes);

  // The slave's path (/dev/pts/N), for the client.
  [[nodiscard]] const std::string& path() const { return path_; }
  // True while a client has the slave open (the master sees no hang-up).
  [[nodiscard]] bool client_connected() const;
  // Bytes accepted while no client was connected (they went nowhere).
  [[nodiscard]] std::uint64_t discarded_bytes() const { return discarded_; }

 private:
  int master_ = -1;
  std::string path_;
  std::uint64_t discarded_ = 0;
};

}  // namespace nanoservo::sim
