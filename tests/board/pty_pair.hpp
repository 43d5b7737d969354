#pragma once
// A pty master opened by the test: its slave path is the "device" the serial layer opens, and
// closing the master is the device going away.
#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <string>

namespace nanoservo::board::testing {

class PtyMaster {
 public:
  PtyMaster() {
    fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd_ >= 0 && ::grantpt(fd_) == 0 && ::unlockpt(fd_) == 0) {
      char name[128];
      if (::ptsname_r(fd_, name, sizeof name) == 0) path_ = name;
    }
  }
  PtyMaster(const PtyMaster&) = delete;
  PtyMaster& operator=(const PtyMaster&) = delete;
  ~PtyMaster() { close(); }

  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::string& slave_path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace nanoservo::board::testing
