// target_qemu_board: the QEMU board image's launcher and its ctests (checks.hpp).
//   target_qemu_board serve|smoke|flood|service-bound|isr-untouched --qemu Q --machine M
//       --image ELF --work DIR [--controller controller.bin] [--nolink-image ELF]
//       [--link-file FILE] [--nm NM]
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "checks.hpp"

namespace {

using namespace nanoservo::qemu_board;

bool parse(int argc, char** argv, Options& o) {
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const std::string value = argv[i + 1];
    if (key == "--qemu") {
      o.launch.qemu = value;
    } else if (key == "--machine") {
      o.launch.machine = value;
    } else if (key == "--image") {
      o.launch.image = value;
    } else if (key == "--work") {
      o.launch.work = value;
    } else if (key == "--controller") {
      o.controller = value;
    } else if (key == "--nolink-image") {
      o.nolink_image = value;
    } else if (key == "--link-file") {
      o.link_file = value;
    } else if (key == "--nm") {
      o.nm = value;
    } else {
      std::fprintf(stderr, "target_qemu_board: unknown option %s\n", key.c_str());
      return false;
    }
  }
  if (o.launch.machine != "mps2-an386" && o.launch.machine != "mps2-an385") {
    std::fprintf(stderr, "target_qemu_board: --machine must be mps2-an386 or mps2-an385\n");
    return false;
  }
  if (!std::filesystem::is_regular_file(o.launch.image)) {
    std::fprintf(stderr, "target_qemu_board: --image %s: no such file\n", o.launch.image.c_str());
    return false;
  }
  return !o.launch.work.empty();
}

}  // namespace

int main(int argc, char** argv) {
  const std::map<std::string, int (*)(const Options&)> modes = {
      {"serve", run_serve},
      {"smoke", run_smoke},
      {"flood", run_flood},
      {"service-bound", run_service_bound},
      {"isr-untouched", run_isr_untouched}};
  Options options;
  const auto mode = argc > 1 ? modes.find(argv[1]) : modes.end();
  if (mode == modes.end() || argc % 2 != 0 || !parse(argc, argv, options)) {
    std::fprintf(stderr,
                 "usage: target_qemu_board serve|smoke|flood|service-bound|isr-untouched --qemu Q "
                 "--machine mps2-an386|mps2-an385 --image ELF --work DIR [--controller FILE] "
                 "[--nolink-image ELF] [--link-file FILE] [--nm NM]\n");
    return 2;
  }
  try {
    return mode->second(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "target_qemu_board: %s\n", e.what());
    return 1;
  }
}
