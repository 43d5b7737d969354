// The host serial layer against a pty pair: the bytes pass raw both ways, and every way a port
// can fail has its own error (tools/board/README.md, "Errors").
#include "nanoservo/board/serial_port.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "pty_pair.hpp"

namespace nanoservo::board {
namespace {

using namespace std::chrono_literals;
using testing::PtyMaster;

std::string message_of(const std::string& path, unsigned baud = 115200) {
  try {
    SerialPort port(path, baud);
  } catch (const PortError& e) {
    return e.what();
  }
  return "opened";
}

PortError::Kind kind_of(const std::string& path) {
  try {
    SerialPort port(path, 115200);
  } catch (const PortError& e) {
    return e.kind();
  }
  return PortError::Kind::kOther;
}

// Every byte value passes unchanged (raw: no CR/LF translation, no XON/XOFF, no echo), and
// nothing comes back that the other side did not send.
TEST(SerialPort, PassesEveryByteValueBothWaysUnchanged) {
  PtyMaster master;
  ASSERT_FALSE(master.slave_path().empty());
  SerialPort port(master.slave_path(), 115200);
  std::array<std::byte, 256> all{};
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::byte>(i);
  ASSERT_EQ(::write(master.fd(), all.data(), all.size()), 256);
  std::array<std::byte, 512> got{};
  std::size_t n = 0;
  for (int i = 0; i < 20 && n < all.size(); ++i) {
    n += port.read(std::span(got).subspan(n), 100ms);
  }
  ASSERT_EQ(n, all.size());
  EXPECT_TRUE(std::equal(all.begin(), all.end(), got.begin()));
  EXPECT_EQ(port.write(all, 100ms), all.size());
  std::array<std::byte, 512> back{};
  std::size_t m = 0;
  for (int i = 0; i < 20 && m < all.size(); ++i) {
    ::usleep(5000);
    const ssize_t r = ::read(master.fd(), back.data() + m, back.size() - m);
    if (r > 0) m += static_cast<std::size_t>(r);
  }
  ASSERT_EQ(m, all.size());
  EXPECT_TRUE(std::equal(all.begin(), all.end(), back.begin()));
}

TEST(SerialPort, ReadTimesOutWithNothingWhenTheDeviceIsSilent) {
  PtyMaster master;
  SerialPort port(master.slave_path(), 115200);
  std::array<std::byte, 16> buffer{};
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(port.read(buffer, 50ms), 0U);
  EXPECT_GE(std::chrono::steady_clock::now() - start, 45ms);
}

TEST(SerialPort, RefusesAMissingPortByName) {
  EXPECT_EQ(message_of("/dev/no-such-port-nanoservo"), "no such port: /dev/no-such-port-nanoservo");
  EXPECT_EQ(kind_of("/dev/no-such-port-nanoservo"), PortError::Kind::kMissing);
}

TEST(SerialPort, RefusesWhatIsNotATerminal) {
  EXPECT_EQ(message_of("/dev/null"), "not a tty: /dev/null");
  const std::filesystem::path file = std::filesystem::temp_directory_path() / "nanoservo-not-a-tty";
  std::ofstream(file) << "x";
  EXPECT_EQ(kind_of(file.string()), PortError::Kind::kNotATty);
  std::filesystem::remove(file);
  EXPECT_EQ(kind_of("/tmp"), PortError::Kind::kNotATty);
}

// A second program on the same port would split the board's byte stream between the two.
TEST(SerialPort, RefusesAPortAnotherSessionHolds) {
  PtyMaster master;
  SerialPort first(master.slave_path(), 115200);
  EXPECT_EQ(kind_of(master.slave_path()), PortError::Kind::kBusy);
  EXPECT_NE(message_of(master.slave_path()).find("port busy: " + master.slave_path()),
            std::string::npos);
}

TEST(SerialPort, IsFreeAgainOnceTheHolderClosesIt) {
  PtyMaster master;
  { SerialPort first(master.slave_path(), 115200); }
  EXPECT_NO_THROW(SerialPort(master.slave_path(), 115200));
}

TEST(SerialPort, RefusesABaudRateTheHostDoesNotOffer) {
  PtyMaster master;
  const std::string m = message_of(master.slave_path(), 12345);
  EXPECT_EQ(m.rfind("--baud 12345: not a rate this host offers (9600, ", 0), 0U) << m;
}

// Root opens anything, so the refusal is only observable for another user.
TEST(SerialPort, RefusesAPortWithoutPermission) {
  if (::geteuid() == 0) GTEST_SKIP() << "root has permission on every port";
  PtyMaster master;
  ASSERT_EQ(::chmod(master.slave_path().c_str(), 0), 0);
  EXPECT_EQ(kind_of(master.slave_path()), PortError::Kind::kPermission);
}

// The device going away (USB unplugged, the virtual board ended) is not a timeout: it is its
// own error, which the CLI maps to exit 3, for a read and for a write. (A pty's hang-up
// discards what its master had sent and the slave not yet read, so no bytes arrive here.)
TEST(SerialPort, ReportsADeviceThatGoesAway) {
  PtyMaster master;
  SerialPort port(master.slave_path(), 115200);
  master.close();
  std::array<std::byte, 16> buffer{};
  try {
    port.read(buffer, 1000ms);
    ADD_FAILURE() << "read returned instead of reporting the lost device";
  } catch (const PortLost& e) {
    EXPECT_NE(std::string(e.what()).find("lost the port " + master.slave_path()), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(port.write(buffer, 100ms), PortLost);
}

}  // namespace
}  // namespace nanoservo::board
