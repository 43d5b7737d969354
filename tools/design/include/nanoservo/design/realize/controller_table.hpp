#pragma once
// The table of every generated controller (README.md): one deterministic
// header that includes each design's generated header and lists {name, &kControllerF32,
// &kControllerQ31}, so a program finds a shipped controller by name without naming each design.
//
// DETERMINISM: the text depends on the set of symbols only (sorted, duplicates refused by the
// caller), never on a design's numerics: a coefficient change leaves the table as it is.
#include <string>
#include <vector>

namespace nanoservo::design::realize {

// The file name the table is written and checked in under, next to the designs' headers.
inline constexpr const char* kControllerTableFile = "all_controllers.hpp";

// `symbols`: the designs' symbols (nanoservo::generated::<symbol>, header <symbol>.hpp), in any
// order; the table lists them sorted.
std::string generate_controller_table(std::vector<std::string> symbols);

}  // namespace nanoservo::design::realize
