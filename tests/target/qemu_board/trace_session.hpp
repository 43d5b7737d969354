#pragma once
// A QEMU board run under the instruction trace (trace_counter.hpp): QEMU started with
// `-singlestep -d exec,nochain -D <fifo>` and the counter reading the FIFO.
#include <filesystem>
#include <memory>

#include "checks.hpp"
#include "qemu_process.hpp"
#include "trace_counter.hpp"

namespace nanoservo::qemu_board {

struct TraceSession {
  std::unique_ptr<TraceCounter> counter;  // declared first: destroyed after QEMU has ended
  std::unique_ptr<QemuProcess> qemu;
};

// `image` with `flags` in -append (e.g. "measure"), traced into work/<name>.fifo.
TraceSession start_traced(const Options& o, const std::filesystem::path& image,
                          std::vector<std::string> flags, const std::string& name);

}  // namespace nanoservo::qemu_board
