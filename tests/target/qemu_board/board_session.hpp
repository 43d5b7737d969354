#pragma once
// The steps the checks share: hello and status decoded, the paper-50hz upload, the scenario's
// configuration, and waiting in simulated time (the board's sample index) with keep-alives.
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "link_client.hpp"
#include "nanoservo/link/messages.hpp"

namespace nanoservo::qemu_board {

inline constexpr auto kAnswerTimeout = std::chrono::seconds(10);
inline constexpr double kLoopRateHz = 20'000.0;

std::optional<link::HelloInfo> hello(LinkClient& client);
std::optional<link::StatusInfo> status(LinkClient& client);

// Uploads `controller` (controller.bin) as "paper-50hz"; true if the commit was accepted.
bool load_controller(LinkClient& client, const std::string& controller);

// The configure request of the board's own configuration (the stage file's scenario, as the
// image boots with it): reference, supervisor limits, the default 500 ms watchdog.
link::ConfigureRequest scenario_configuration(const std::string& numeric);

// Sends status every 100 ms of wall time (the host's keep-alive) until the board's sample index
// has advanced by `samples` or `state` is reached (when given); the last status.
std::optional<link::StatusInfo> wait_samples(LinkClient& client, std::uint32_t samples,
                                             std::optional<std::uint8_t> state = std::nullopt);

void print_status(const char* label, const link::StatusInfo& s);

}  // namespace nanoservo::qemu_board
