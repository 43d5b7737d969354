#include "trace_counter.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>

#include <chrono>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <vector>

#include "nanoservo/bench_target/image_run.hpp"
#include "nanoservo/bench_target/trace.hpp"

namespace nanoservo::qemu_board {
namespace {

constexpr std::size_t kPipeBytes = 1U << 20;  // Linux's default pipe-max-size

void add(RegionFigures& f, std::uint64_t n) {
  f.min = f.count == 0 ? n : std::min(f.min, n);
  f.max = std::max(f.max, n);
  ++f.count;
}

}  // namespace

Markers read_markers(const std::filesystem::path& elf, const std::string& nm) {
  std::istringstream listing(bench_target::run_command(
      nm + " -S -C --defined-only " + bench_target::shell_quote(elf.string()), "nm"));
  std::map<std::string, MarkerRange> found;
  for (const bench_target::FunctionSymbol& s : bench_target::parse_function_symbols(listing)) {
    found[s.name] = {s.address, s.size};
  }
  // The `_nolink` image has no service markers (nothing calls them, the link drops them).
  const auto get = [&](const std::string& name) {
    const auto it = found.find(name);
    if (it != found.end()) return it->second;
    if (name.rfind("link_service", 0) == 0) return MarkerRange{0xFFFF'FFFFU, 0};
    throw std::runtime_error(elf.string() + " has no marker " + name);
  };
  Markers m;
  const char* names[kRegions] = {"link_service", "control_tick", "servo_tick"};
  for (int r = 0; r < kRegions; ++r) {
    m.begin[r] = get(std::string(names[r]) + "_begin");
    m.end[r] = get(std::string(names[r]) + "_end");
  }
  return m;
}

TraceCounter::TraceCounter(const std::filesystem::path& fifo, const Markers& markers)
    : fifo_(fifo), markers_(markers) {
  std::filesystem::remove(fifo_);
  if (mkfifo(fifo_.c_str(), 0600) != 0) throw std::runtime_error("mkfifo " + fifo_.string());
  reader_ = std::thread([this] { run(); });
}

TraceCounter::~TraceCounter() {
  finish();
  std::filesystem::remove(fifo_);
}

void TraceCounter::finish() {
  if (reader_.joinable()) reader_.join();  // ends when QEMU closes the FIFO
}

// QEMU flushes its log after every line, so each trace line is one write() into the FIFO. A
// reader blocked in read() is woken by every one of them, and the context switch per line, not
// QEMU, then sets the pace (about 75 000 lines/s on two cores). So the reader drains the pipe in
// large reads and, when it found little, sleeps long enough for QEMU to fill a good part of an
// enlarged pipe without waking anyone.
void TraceCounter::run() {
  const int fd = ::open(fifo_.c_str(), O_RDONLY);
  if (fd < 0) return;
  static_cast<void>(::fcntl(fd, F_SETPIPE_SZ, kPipeBytes));  // best effort: the default works
  std::vector<char> chunk(kPipeBytes);
  std::string line;
  for (;;) {
    const ssize_t n = ::read(fd, chunk.data(), chunk.size());
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    for (const char c : std::string_view(chunk.data(), static_cast<std::size_t>(n))) {
      if (c != '\n') {
        line.push_back(c);
        continue;
      }
      if (const auto pc = bench_target::trace_line_pc(line)) {
        ++lines_;
        take(*pc);
      }
      line.clear();
    }
    if (static_cast<std::size_t>(n) < kPipeBytes / 4) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  ::close(fd);
}

void TraceCounter::take(std::uint32_t pc) {
  for (int r = 0; r < kRegions; ++r) {
    if (pc == markers_.begin[r].address) {
      inside_[r] = true;
      count_[r] = 0;
    } else if (pc == markers_.end[r].address && inside_[r]) {
      inside_[r] = false;
      finish(static_cast<Region>(r), count_[r]);
    }
  }
  for (int r = 0; r < kRegions; ++r) {
    if (markers_.begin[r].contains(pc) || markers_.end[r].contains(pc)) return;
  }
  for (int r = 0; r < kRegions; ++r) {
    if (inside_[r]) ++count_[r];
  }
}

void TraceCounter::finish(Region region, std::uint64_t n) {
  const std::lock_guard lock(mutex_);
  switch (region) {
    case Region::kService:
      add(service_[phase_], n);
      return;
    case Region::kHandler:
      add(handler_, n);
      return;
    case Region::kOnTick:
      on_tick_.push_back(static_cast<std::uint32_t>(n));
      return;
  }
}

void TraceCounter::set_phase(const std::string& phase) {
  const std::lock_guard lock(mutex_);
  phase_ = phase;
}

void TraceCounter::settle(std::uint64_t lines) {
  const std::uint64_t target = lines_.load() + lines;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (lines_.load() < target && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::map<std::string, RegionFigures> TraceCounter::service_by_phase() {
  const std::lock_guard lock(mutex_);
  return service_;
}

RegionFigures TraceCounter::handler() {
  const std::lock_guard lock(mutex_);
  return handler_;
}

std::vector<std::uint32_t> TraceCounter::on_tick() {
  const std::lock_guard lock(mutex_);
  return on_tick_;
}

}  // namespace nanoservo::qemu_board
