// include_direction_check ROOT COMPONENTS_FILE: the include-direction check on a tree (test
// layout.include_direction runs it on the repository). Prints every violation, one a line, and
// exits 1 if there is any, 2 for unusable input.
#include <fstream>
#include <iostream>
#include <sstream>

#include "include_direction.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: include_direction_check ROOT COMPONENTS_FILE\n";
    return 2;
  }
  std::ifstream in(argv[2]);
  if (!in) {
    std::cerr << "include_direction_check: cannot read " << argv[2] << "\n";
    return 2;
  }
  std::ostringstream text;
  text << in.rdbuf();
  try {
    const auto components = nanoservo::layout::parse_components(text.str());
    const auto result = nanoservo::layout::check_include_direction(argv[1], components);
    for (const auto& v : result.violations) std::cout << v.message << "\n";
    std::cout << result.files << " files, " << result.includes << " includes within the tree, "
              << result.violations.size() << " against the declared order\n";
    return result.violations.empty() ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "include_direction_check: " << e.what() << "\n";
    return 2;
  }
}
