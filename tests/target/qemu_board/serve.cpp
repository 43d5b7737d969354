// `serve`: the QEMU board image for a person at a terminal, as `nanoservo virtual-board` is the
// virtual board: prints "qemu board on /dev/pts/N" (and writes the path to --link-file), runs
// until SIGINT or SIGTERM, then stops QEMU.
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include "checks.hpp"

namespace nanoservo::qemu_board {
namespace {

volatile std::sig_atomic_t g_stop = 0;

void request_stop(int) {
  g_stop = 1;
}

}  // namespace

int run_serve(const Options& o) {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  QemuProcess qemu(o.launch);
  std::printf("qemu board on %s\n", qemu.pty().c_str());
  std::fflush(stdout);
  if (!o.link_file.empty()) {
    const std::filesystem::path temporary = o.link_file.string() + ".tmp";
    std::ofstream(temporary) << qemu.pty() << "\n";
    std::filesystem::rename(temporary, o.link_file);
  }
  std::fprintf(stderr, "qemu board: %s, %s, idle, no controller; -icount %s; stop with Ctrl-C\n",
               o.launch.machine.c_str(), numeric_of(o.launch.machine).c_str(), kIcount);
  while (g_stop == 0 && qemu.running()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const bool ended_by_itself = !qemu.running();
  qemu.stop();
  if (!o.link_file.empty()) std::filesystem::remove(o.link_file);
  if (ended_by_itself) {
    std::fprintf(stderr, "qemu board: QEMU ended by itself:\n%s", qemu.log().c_str());
    return 1;
  }
  std::fprintf(stderr, "qemu board: stopped\n");
  return 0;
}

}  // namespace nanoservo::qemu_board
