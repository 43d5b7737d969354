#pragma once
// The host end of a board's serial link: a serial device (the NUCLEO's ST-LINK virtual COM port,
// /dev/ttyACM0) or a pseudo-terminal (`nanoservo virtual-board`, QEMU's UART), opened raw 8N1 at
// a baud rate and held exclusively, so two host programs never split one board's byte stream.
//
// Two kinds of failure, because the CLI answers them differently (tools/board/README.md):
//   PortError  the port cannot be used: no such port, busy, permission denied, not a tty, a
//              baud rate the host does not offer. Bad input, exit 2.
//   PortLost   a port that worked has gone (USB unplugged, the virtual board or QEMU ended):
//              EIO, ENXIO, ENODEV or a hang-up. Exit 3: whatever was being done is incomplete.
#include <chrono>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>

namespace nanoservo::board {

class PortError : public std::runtime_error {
 public:
  enum class Kind { kMissing, kBusy, kPermission, kNotATty, kBadBaud, kOther };
  PortError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

class PortLost : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort {
 public:
  // Opens `path` raw 8N1 at `baud` with exclusive access (flock and TIOCEXCL) and discards
  // what was queued before the open (a previous session's bytes). Throws PortError.
  SerialPort(const std::string& path, unsigned baud);
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  ~SerialPort();

  // Bytes received, waiting up to `timeout` for the first one; 0 when none arrived in time.
  // Throws PortLost when the device has gone.
  std::size_t read(std::span<std::byte> into, std::chrono::milliseconds timeout);
  // Writes all of `bytes`, waiting up to `timeout` for room; returns the bytes written (fewer
  // only on a timeout). Throws PortLost when the device has gone.
  std::size_t write(std::span<const std::byte> bytes, std::chrono::milliseconds timeout);

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] unsigned baud() const { return baud_; }

 private:
  // Waits for `events` (poll) up to `timeout`; false on a timeout, throws PortLost on a hang-up.
  bool wait(short events, std::chrono::milliseconds timeout);
  [[noreturn]] void lost(const std::string& what, int error) const;

  std::string path_;
  unsigned baud_;
  int fd_ = -1;
};

// The baud rates termios offers here, for --help and the refusal of another.
std::string supported_bauds();

}  // namespace nanoservo::board
