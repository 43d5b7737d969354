// A stand-in device on a pty for the host's bad-input tests (board_bad_device.sh): it prints
// its path like `nanoservo virtual-board` and then, by mode,
//   v2      answers every command frame as a firmware of protocol version 2 would: status
//           version mismatch, the u8 version as payload, the command's sequence and id echoed
//           (firmware/link/README.md, "Frames": bytes 0-7 of a response mean the same in every
//           version);
//   silent  reads and never answers (a device without the command link).
// It runs until SIGTERM or for the seconds given.
// Usage: fake_link_device v2|silent SECONDS
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "nanoservo/link/frame_codec.hpp"
#include "pty_port.hpp"

namespace {

using namespace nanoservo;

void answer_as_version_2(sim::PtyPort& port, std::span<const std::byte> frame) {
  const link::ParsedCommand c = link::parse_command(frame);
  if (c.error != link::FrameError::kNone) return;
  const std::array<std::byte, 1> version{std::byte{2}};
  link::ResponseHeader h{c.header.sequence, c.header.command, link::Status::kVersionMismatch,
                         link::Reason::kVersionMismatch, 2};
  std::array<std::byte, link::kMaxResponseLineBytes> line{};
  const std::size_t n = link::encode_response(h, version, line);
  port.write(std::span<const std::byte>(line.data(), n));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: fake_link_device v2|silent SECONDS\n");
    return 2;
  }
  const std::string mode = argv[1];
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(std::stoi(argv[2]));
  sim::PtyPort port;
  std::printf("virtual board on %s\n", port.path().c_str());
  std::fflush(stdout);
  link::FrameAssembler<link::kMaxCommandFrameBytes> assembler;
  std::array<std::byte, 256> in{};
  while (std::chrono::steady_clock::now() < end) {
    const std::size_t n = port.read(in);
    for (std::size_t i = 0; i < n; ++i) {
      if (assembler.feed(in[i]) == link::Assembly::kFrame && mode == "v2") {
        answer_as_version_2(port, assembler.frame());
      }
    }
    if (n == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return 0;
}
