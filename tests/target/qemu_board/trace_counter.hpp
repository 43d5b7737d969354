#pragma once
// Instructions per marked region of the QEMU board image, counted from QEMU's instruction trace
// as `nanoservo bench` counts its cases (tools/bench/target: `-singlestep -d exec,nochain`, one
// trace line per executed instruction, the regions between two noinline marker functions whose
// addresses `nm` gives). Read live from a FIFO (the trace of a running board is gigabytes), so
// the host can attribute each region to the phase it is driving.
//
// Regions: link_service_begin .. link_service_end (one BoardRuntime::service() call, interrupts
// masked in the image's measure mode, so no tick handler lines inside), control_tick_begin ..
// control_tick_end (the tick handler: stage step and ServoApp::on_tick) and servo_tick_begin ..
// servo_tick_end (ServoApp::on_tick alone, inside the handler). Lines of the marker functions
// themselves are not counted.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace nanoservo::qemu_board {

struct MarkerRange {
  std::uint32_t address = 0;
  std::uint32_t size = 0;
  [[nodiscard]] bool contains(std::uint32_t pc) const {
    return pc >= address && pc < address + size;
  }
};

enum class Region : int { kService = 0, kHandler = 1, kOnTick = 2 };
inline constexpr int kRegions = 3;

struct Markers {
  MarkerRange begin[kRegions], end[kRegions];
};

// The six markers of `elf`, through arm-none-eabi-nm; throws if one is missing.
Markers read_markers(const std::filesystem::path& elf, const std::string& nm);

struct RegionFigures {
  std::uint64_t count = 0;
  std::uint64_t max = 0;
  std::uint64_t min = 0;
};

class TraceCounter {
 public:
  // Creates the FIFO and starts reading it (QEMU's -D opens it for writing).
  TraceCounter(const std::filesystem::path& fifo, const Markers& markers);
  ~TraceCounter();
  TraceCounter(const TraceCounter&) = delete;
  TraceCounter& operator=(const TraceCounter&) = delete;

  // Service calls that end from now on are counted under `phase`.
  void set_phase(const std::string& phase);
  // Waits until `lines` more trace lines were read since the call, or 5 s passed: what QEMU
  // buffered before is then counted.
  void settle(std::uint64_t lines);

  // Waits until QEMU has closed the trace (it ended or was stopped) and everything is counted.
  void finish();

  [[nodiscard]] std::map<std::string, RegionFigures> service_by_phase();
  [[nodiscard]] RegionFigures handler();
  // on_tick's instructions, one entry per tick in order (entry n: sample index n).
  [[nodiscard]] std::vector<std::uint32_t> on_tick();
  [[nodiscard]] std::uint64_t lines() const { return lines_.load(); }

 private:
  void run();
  void take(std::uint32_t pc);
  void finish(Region region, std::uint64_t n);

  std::filesystem::path fifo_;
  Markers markers_;
  std::thread reader_;
  std::atomic<std::uint64_t> lines_{0};
  std::mutex mutex_;
  std::string phase_ = "boot";
  std::map<std::string, RegionFigures> service_;
  RegionFigures handler_;
  std::vector<std::uint32_t> on_tick_;
  bool inside_[kRegions] = {};
  std::uint64_t count_[kRegions] = {};
};

}  // namespace nanoservo::qemu_board
