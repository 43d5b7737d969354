#include "trace_session.hpp"

namespace nanoservo::qemu_board {

TraceSession start_traced(const Options& o, const std::filesystem::path& image,
                          std::vector<std::string> flags, const std::string& name) {
  LaunchSpec spec = o.launch;
  spec.image = image;
  spec.work = o.launch.work / name;
  spec.flags = std::move(flags);
  std::filesystem::create_directories(spec.work);
  const std::filesystem::path fifo = spec.work / "trace.fifo";
  spec.extra = {"-singlestep", "-d", "exec,nochain", "-D", fifo.string()};
  TraceSession session;
  session.counter = std::make_unique<TraceCounter>(fifo, read_markers(image, o.nm));
  session.qemu = std::make_unique<QemuProcess>(spec);
  return session;
}

}  // namespace nanoservo::qemu_board
