#include "nanoservo/board/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace nanoservo::board {
namespace {

struct BaudRate {
  unsigned baud;
  speed_t speed;
};

constexpr BaudRate kBauds[] = {
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {921600, B921600},   {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000},
    {3000000, B3000000}, {4000000, B4000000},
};

speed_t speed_for(unsigned baud) {
  for (const BaudRate& b : kBauds) {
    if (b.baud == baud) return b.speed;
  }
  throw PortError(PortError::Kind::kBadBaud, "--baud " + std::to_string(baud) +
                                                 ": not a rate this host offers (" +
                                                 supported_bauds() + ")");
}

// The open's errno as the user's problem with the port.
[[noreturn]] void refuse_open(const std::string& path, int error) {
  using Kind = PortError::Kind;
  switch (error) {
    case ENOENT:
    case ENXIO:
    case ENODEV:
      throw PortError(Kind::kMissing, "no such port: " + path);
    case EACCES:
    case EPERM:
      throw PortError(Kind::kPermission,
                      "permission denied: " + path + " (on Debian: be in the dialout group)");
    case EISDIR:
      throw PortError(Kind::kNotATty, "not a tty: " + path);
    case EBUSY:
      throw PortError(Kind::kBusy, "port busy: " + path + " (another program has it open)");
    default:
      throw PortError(Kind::kOther, "cannot open port " + path + ": " + std::strerror(error));
  }
}

// Raw 8N1 without flow control: every byte as sent, no echo, no line editing, no signals.
void make_raw(int fd, speed_t speed, const std::string& path) {
  termios t{};
  if (::tcgetattr(fd, &t) != 0) {
    throw PortError(PortError::Kind::kNotATty, "not a tty: " + path);
  }
  ::cfmakeraw(&t);
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS | CSIZE);
  t.c_cflag |= CS8 | CLOCAL | CREAD;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  ::cfsetispeed(&t, speed);
  ::cfsetospeed(&t, speed);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) {
    throw PortError(PortError::Kind::kOther,
                    "cannot set " + path + " to raw 8N1: " + std::strerror(errno));
  }
}

}  // namespace

std::string supported_bauds() {
  std::string list;
  for (const BaudRate& b : kBauds) list += (list.empty() ? "" : ", ") + std::to_string(b.baud);
  return list;
}

SerialPort::SerialPort(const std::string& path, unsigned baud) : path_(path), baud_(baud) {
  const speed_t speed = speed_for(baud);
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) refuse_open(path, errno);
  try {
    if (!::isatty(fd_)) throw PortError(PortError::Kind::kNotATty, "not a tty: " + path);
    // flock holds for root too (TIOCEXCL does not stop root from opening the device again).
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      throw PortError(PortError::Kind::kBusy,
                      "port busy: " + path + " (another program has it open)");
    }
    ::ioctl(fd_, TIOCEXCL);
    make_raw(fd_, speed, path);
    ::tcflush(fd_, TCIOFLUSH);
  } catch (...) {
    ::close(fd_);
    throw;
  }
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) {
    ::ioctl(fd_, TIOCNXCL);
    ::close(fd_);
  }
}

void SerialPort::lost(const std::string& what, int error) const {
  throw PortLost("lost the port " + path_ + ": " + what +
                 (error != 0 ? std::string(" (") + std::strerror(error) + ")" : ""));
}

bool SerialPort::wait(short events, std::chrono::milliseconds timeout) {
  pollfd p{fd_, events, 0};
  int ready = 0;
  do {
    ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (ready < 0 && errno == EINTR);
  if (ready < 0) lost("poll failed", errno);
  if (ready == 0) return false;
  // Bytes that arrived before a hang-up are still read; the next call reports it.
  if ((p.revents & events) != 0) return true;
  if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) lost("the device hung up", 0);
  return false;
}

std::size_t SerialPort::read(std::span<std::byte> into, std::chrono::milliseconds timeout) {
  if (into.empty() || !wait(POLLIN, timeout)) return 0;
  const ssize_t n = ::read(fd_, into.data(), into.size());
  if (n > 0) return static_cast<std::size_t>(n);
  if (n == 0) lost("the device hung up", 0);  // readable with no byte: end of file
  if (errno == EAGAIN || errno == EINTR) return 0;
  lost("read failed", errno);
}

std::size_t SerialPort::write(std::span<const std::byte> bytes, std::chrono::milliseconds timeout) {
  std::size_t done = 0;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno != EAGAIN && errno != EINTR) lost("write failed", errno);
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0 || !wait(POLLOUT, left)) break;
  }
  return done;
}

}  // namespace nanoservo::board
