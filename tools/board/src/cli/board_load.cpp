// `nanoservo board load DIR|controller.bin`: uploads a controller (firmware/link/README.md,
// "Load sequence") after checking on the host that it was designed for the board's loop rate
// and has the board's numeric format; a progress line per chunk, then the board's verdict.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>

#include "board_link.hpp"
#include "board_options.hpp"
#include "board_upload.hpp"

namespace nanoservo::cli {
namespace {

void show_chunk(std::size_t sent, std::size_t total) {
  static const bool terminal = ::isatty(STDERR_FILENO) != 0;
  std::fprintf(stderr, "%sload  %4zu / %zu bytes%s", terminal ? "\r" : "", sent, total,
               terminal && sent < total ? "" : "\n");
  std::fflush(stderr);
}

void load(board::BoardSession& session, const ControllerFile& c) {
  const link::HelloInfo h = hello(session);
  check_against(c, h);
  const link::CommitInfo info = upload(session, c, h, show_chunk);
  std::printf("loaded     %s as '%s': CRC-32 0x%08x, coefficient generation %u, %s\n",
              c.path.c_str(), c.name.c_str(), info.blob_crc, info.coefficient_generation,
              info.saved != 0 ? "the board's store accepted it (flash on a NUCLEO; a board "
                                "without flash keeps it until it restarts)"
                              : "the board's store did not keep it (it runs until a restart)");
}

}  // namespace

void add_board_load(CLI::App& board, std::shared_ptr<const BoardOptions> options) {
  auto path = std::make_shared<std::string>();
  CLI::App* sub = board.add_subcommand(
      "load",
      "Upload a controller: DIR (its controller.bin, from `nanoservo design --out DIR`) or the\n"
      "file. Refused before uploading when it was designed for another loop rate than the\n"
      "board's or lacks its numeric format (exit 2); the board must be idle.");
  sub->add_option("controller", *path, "DIR or controller.bin")->required();
  sub->fallthrough();
  sub->callback([options, path] {
    const ControllerFile c = read_controller(*path);  // bad input before the port is opened
    with_board(*options, [&](board::BoardSession& s) { load(s, c); });
  });
}

}  // namespace nanoservo::cli
