// nanoservo: design, simulate and benchmark the robust antiwindup tracking controller.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "cli_support.hpp"
#include "subcommands.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "nanoservo: robust antiwindup tracking control for PZT nanostages.\n"
      "Design the controller, run host-in-the-loop simulations, check timing budgets.",
      "nanoservo"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "nanoservo 0.1.0");
#ifdef NANOSERVO_HAVE_DESIGN
  nanoservo::cli::add_design_command(app);
#endif
#ifdef NANOSERVO_HAVE_SIM
  nanoservo::cli::add_sim_command(app);
#endif
#ifdef NANOSERVO_HAVE_BENCH
  nanoservo::cli::add_bench_command(app);
#endif
#ifdef NANOSERVO_HAVE_VIRTUAL_BOARD
  nanoservo::cli::add_virtual_board_command(app);
#endif
#ifdef NANOSERVO_HAVE_BOARD
  nanoservo::cli::add_board_command(app);
#endif
#ifdef NANOSERVO_HAVE_IDENTIFY
  nanoservo::cli::add_identify_command(app);
#endif
  try {
    app.parse(argc, argv);
    if (app.get_subcommands().empty()) {
      std::fprintf(stderr, "nanoservo: error: a subcommand is required; see nanoservo --help\n");
      return 2;
    }
  } catch (const CLI::ParseError& error) {
    // CLI11 prints the message (or the help) and has its own codes (105, 106, ...); every
    // error leaves with the one bad-input code, 2, as the subcommands' --help says.
    return app.exit(error) == 0 ? 0 : 2;
  } catch (const nanoservo::cli::UserError& error) {
    std::fprintf(stderr, "nanoservo: error: %s\n", error.what());
    return 2;
  } catch (const nanoservo::cli::DeviceLost& error) {
    std::fprintf(stderr, "nanoservo: error: %s\n", error.what());
    return 3;
  } catch (const nanoservo::cli::Interrupted& error) {
    std::fprintf(stderr, "nanoservo: %s\n", error.what());
    return 130;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "nanoservo: internal error: %s\n", error.what());
    return 3;
  }
  return 0;
}
