#pragma once
// The build's identity for hello. NANOSERVO_BUILD_HASH is a compile definition the image's
// build sets for every translation unit (e.g. the git commit); "unknown" without one.
#include <string_view>

#ifndef NANOSERVO_BUILD_HASH
#define NANOSERVO_BUILD_HASH "unknown"
#endif

namespace nanoservo::link {

inline constexpr std::string_view kBuildHash = NANOSERVO_BUILD_HASH;

}  // namespace nanoservo::link
