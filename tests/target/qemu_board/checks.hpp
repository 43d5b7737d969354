#pragma once
// The QEMU board checks (tests/target/CMakeLists.txt registers one ctest each) and the
// launcher a person runs by hand (`serve`). Each check starts the image, drives it over the
// pty and prints its figures; it returns 0 if every assertion held, 1 otherwise, 2 on bad
// arguments.
#include <filesystem>
#include <string>

#include "qemu_process.hpp"

namespace nanoservo::qemu_board {

struct Options {
  LaunchSpec launch;
  std::filesystem::path controller;    // controller.bin (`nanoservo design --out`)
  std::filesystem::path nolink_image;  // isr check: the image with the link compiled out
  std::filesystem::path link_file;     // serve: the pty path is written here
  std::string nm = "arm-none-eabi-nm";
};

int run_serve(const Options& options);
int run_smoke(const Options& options);
int run_flood(const Options& options);
int run_service_bound(const Options& options);
int run_isr_untouched(const Options& options);

// Prints "FAIL: what" and returns false when !ok.
bool check(bool ok, const std::string& what);

}  // namespace nanoservo::qemu_board
