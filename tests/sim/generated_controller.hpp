#pragma once
// The shipped controllers (firmware/generated) for the tests that run them. A build without one
// cannot run those tests: with NANOSERVO_REQUIRE_ALL_TOOLS=OFF they skip, with it ON (the
// default, and the CI presets) they fail, so CI never passes with them left out
// (cmake/TestTools.cmake).
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "controller_source.hpp"
#include "required_tools.hpp"
#include "scenario.hpp"

namespace nanoservo::sim::testing {

inline std::optional<ControllerSet> generated_controller(const std::string& name) {
  try {
    return builtin_controller(name);
  } catch (const ScenarioError&) {
    return std::nullopt;
  }
}

}  // namespace nanoservo::sim::testing

// Ends the test (a return statement, like GTEST_SKIP) as skipped or failed; streams a reason.
#if NANOSERVO_REQUIRE_ALL_TOOLS
#define NANOSERVO_SKIP_OR_FAIL() GTEST_FAIL() << "NANOSERVO_REQUIRE_ALL_TOOLS: "
#else
#define NANOSERVO_SKIP_OR_FAIL() GTEST_SKIP()
#endif

// Declares `const ControllerSet& var`, the generated controller `name`, or ends the test.
#define CONTROLLER_OR_SKIP(var, name)                                                        \
  const std::optional<ControllerSet> var##_opt =                                             \
      ::nanoservo::sim::testing::generated_controller(name);                                 \
  if (!var##_opt) NANOSERVO_SKIP_OR_FAIL() << "no generated " << (name) << " in this build"; \
  const ControllerSet& var = *var##_opt
