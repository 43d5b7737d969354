#pragma once
// The include-direction check: every quoted #include of the tree must name a file of the
// including file's own component or of a component below it in the declared order
// (cmake/ComponentOrder.cmake, written by CMake to components.txt). Test layout.include_direction
// runs it on the repository; tests/layout/include_direction_test.cpp shows it fails on a
// back-include.
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace nanoservo::layout {

struct Component {
  std::string name;
  std::vector<std::string> paths;    // relative to the root: folders or single files
  std::vector<std::string> depends;  // direct dependencies, by name
};

// Parses components.txt: one line a component, "name|path,path|dep,dep". Throws
// std::runtime_error naming the line for a malformed one or an undeclared dependency.
std::vector<Component> parse_components(const std::string& text);

struct Violation {
  std::string file;  // relative to the root
  int line = 0;
  std::string include;  // as written between the quotes
  std::string message;  // the whole rule, one line
};

struct CheckResult {
  std::size_t files = 0;
  std::size_t includes = 0;  // quoted includes that name a file of the tree
  std::vector<Violation> violations;
};

// Scans every C/C++ source and header under the components' paths below `root`.
CheckResult check_include_direction(const std::filesystem::path& root,
                                    const std::vector<Component>& components);

}  // namespace nanoservo::layout
