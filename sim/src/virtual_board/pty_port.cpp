#include "pty_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace nanoservo::sim {
namespace {

[[noreturn]] void fail(const std::string& what) {
  throw PtyError("pseudo-terminal: " + what + ": " + std::strerror(errno));
}

}  // namespace

PtyPort::PtyPort() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (master_ < 0) fail("posix_openpt");
  char name[128];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 ||
      ::ptsname_r(master_, name, sizeof name) != 0) {
    const int error = errno;
    ::close(master_);
    errno = error;
    fail("grantpt/unlockpt/ptsname");
  }
  path_ = name;
  // Raw 8N1 on the slave (termios on the master fd applies to its slave), and the slave opened
  // and closed once: until then the master reports no hang-up, so client_connected() could not
  // tell "never connected" from "connected".
  const int slave = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios t{};
  if (slave < 0 || ::tcgetattr(slave, &t) != 0) {
    const int error = errno;
    if (slave >= 0) ::close(slave);
    ::close(master_);
    errno = error;
    fail("open " + path_);
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  ::tcsetattr(slave, TCSANOW, &t);
  ::close(slave);
}

PtyPort::~PtyPort() {
  if (master_ >= 0) ::close(master_);
}

bool PtyPort::client_connected() const {
  pollfd p{master_, POLLOUT, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  return (p.revents & POLLHUP) == 0;
}

std::size_t PtyPort::read(std::span<std::byte> into) {
  if (into.empty()) return 0;
  const ssize_t n = ::read(master_, into.data(), into.size());
  // EAGAIN: nothing yet; EIO: no client (the master of a pty without a slave open).
  return n > 0 ? static_cast<std::size_t>(n) : 0U;
}

std::size_t PtyPort::write(std::span<const std::byte> bytes) {
  if (bytes.empty()) return 0;
  if (!client_connected()) {
    discarded_ += bytes.size();
    return bytes.size();
  }
  const ssize_t n = ::write(master_, bytes.data(), bytes.size());
  if (n >= 0) return static_cast<std::size_t>(n);
  if (errno == EAGAIN || errno == EINTR) return 0;
  // The client went away between the check and the write: as above, the bytes go nowhere.
  discarded_ += bytes.size();
  return bytes.size();
}

}  // namespace nanoservo::sim
