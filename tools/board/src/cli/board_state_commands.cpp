// `nanoservo board info|status|arm|stop|disarm|clear-fault`: one command each, the board's
// verdict printed (firmware/link/README.md, "Commands").
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "board_link.hpp"
#include "board_options.hpp"
#include "cli_support.hpp"

namespace nanoservo::cli {
namespace {

using link::CommandId;

void info(board::BoardSession& s) {
  std::printf("board      %s\n%s", s.path().c_str(), describe(hello(s)).c_str());
}

void show_status(board::BoardSession& s) {
  hello(s);  // the version check first: a status of another version would not parse
  std::printf("board      %s\n%s", s.path().c_str(), describe(status(s)).c_str());
}

void simple(board::BoardSession& s, CommandId id) {
  hello(s);
  expect_ok(s.request(id), id);
  std::printf("%s: ok; state %s\n", link::to_string(id), state_name(status(s).state).c_str());
}

CLI::App* add_plain(CLI::App& board, const char* name, const char* help,
                    std::shared_ptr<const BoardOptions> options,
                    std::function<void(board::BoardSession&)> body) {
  CLI::App* sub = board.add_subcommand(name, help);
  sub->fallthrough();  // `board NAME --port P` as well as `board --port P NAME`
  sub->callback([options, body] { with_board(*options, body); });
  return sub;
}

}  // namespace

void add_board_state_commands(CLI::App& board, std::shared_ptr<const BoardOptions> options) {
  add_plain(board, "info",
            "The board's hello: firmware, build, loop rate, numeric format, "
            "protocol version, loaded controller.",
            options, info);
  add_plain(board, "status", "State, latched fault, counters, largest step cycles.", options,
            show_status);
  add_plain(board, "arm",
            "Arm (needs a verified controller for the board's loop rate). The link watchdog "
            "(default 500 ms) disarms it unless a host keeps talking: `board monitor` does.",
            options, [](board::BoardSession& s) { simple(s, CommandId::kArm); });
  add_plain(board, "disarm", "Disarm: the output ramps to the safe code.", options,
            [](board::BoardSession& s) { simple(s, CommandId::kDisarm); });
  add_plain(board, "clear-fault", "Clear a latched fault (once the output is at the safe code).",
            options, [](board::BoardSession& s) { simple(s, CommandId::kClearFault); });
  auto bound_s = std::make_shared<double>(5.0);
  CLI::App* stop = add_plain(
      board, "stop",
      "Stop: the reference ramps back to rest, then the board disarms; waits until the board "
      "reports idle (at most --timeout seconds, else exit 3).",
      options, [bound_s](board::BoardSession& s) {
        hello(s);
        const auto bound = std::chrono::milliseconds(std::llround(*bound_s * 1e3));
        const link::StatusInfo st = stop_and_wait(s, bound);
        std::printf("stop: %s\n", state_name(st.state).c_str());
      });
  stop->add_option("--timeout", *bound_s, "seconds to wait for idle")->capture_default_str();
}

}  // namespace nanoservo::cli
