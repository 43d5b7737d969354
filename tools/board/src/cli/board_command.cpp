// `nanoservo board`: operate a board (NUCLEO-G474RE, `nanoservo virtual-board`, the QEMU image)
// over its serial link.
#include <memory>

#include "board_options.hpp"
#include "nanoservo/board/serial_port.hpp"
#include "subcommands.hpp"

namespace nanoservo::cli {

void add_board_command(CLI::App& app) {
  auto options = std::make_shared<BoardOptions>();
  CLI::App* board = app.add_subcommand(
      "board",
      "Operate a board over its serial link: a NUCLEO-G474RE (/dev/ttyACM0), `nanoservo\n"
      "virtual-board` or the QEMU image (the pty they print). Bad input (a missing, busy or\n"
      "unreadable port, a firmware of another protocol version, a command the board refuses):\n"
      "one message, exit 2; a port that goes away or a board that does not answer: exit 3,\n"
      "with nothing written.");
  board->add_option("--port", options->port, "serial device or pty of the board")->required();
  board->add_option("--baud", options->baud, "baud rate (" + board::supported_bauds() + ")")
      ->capture_default_str();
  board->require_subcommand(1);
  add_board_state_commands(*board, options);
  add_board_load(*board, options);
  add_board_track(*board, options);
  add_board_monitor(*board, options);
  add_board_run(*board, options);
}

}  // namespace nanoservo::cli
