#include "include_direction.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace nanoservo::layout {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

bool is_source(const fs::path& p) {
  static const std::set<std::string> kExtensions{".hpp", ".cpp", ".h", ".c", ".inc"};
  return kExtensions.contains(p.extension().string());
}

bool under(const std::string& file, const std::string& path) {
  return file == path || (file.size() > path.size() && file.compare(0, path.size(), path) == 0 &&
                          file[path.size()] == '/');
}

struct Tree {
  std::map<std::string, std::string> owner;  // file -> component
  std::vector<std::string> files;
};

// The component owning `file`: the one with the longest matching path, empty if none.
std::string owner_of(const std::string& file, const std::vector<Component>& components) {
  std::string best;
  std::size_t best_length = 0;
  for (const Component& c : components) {
    for (const std::string& path : c.paths) {
      if (under(file, path) && path.size() > best_length) {
        best = c.name;
        best_length = path.size();
      }
    }
  }
  return best;
}

Tree scan(const fs::path& root, const std::vector<Component>& components) {
  std::set<std::string> tops;
  for (const Component& c : components) {
    for (const std::string& path : c.paths) tops.insert(path.substr(0, path.find('/')));
  }
  Tree tree;
  for (const std::string& top : tops) {
    if (!fs::is_directory(root / top)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      if (!entry.is_regular_file() || !is_source(entry.path())) continue;
      const std::string file = fs::relative(entry.path(), root).generic_string();
      tree.files.push_back(file);
      tree.owner[file] = owner_of(file, components);
    }
  }
  std::sort(tree.files.begin(), tree.files.end());
  return tree;
}

std::set<std::string> reachable(const std::string& name,
                                const std::map<std::string, const Component*>& by_name) {
  std::set<std::string> seen{name};
  std::vector<std::string> stack{name};
  while (!stack.empty()) {
    const std::string current = stack.back();
    stack.pop_back();
    for (const std::string& d : by_name.at(current)->depends) {
      if (seen.insert(d).second) stack.push_back(d);
    }
  }
  return seen;
}

// The files of the tree an include can name: the including file's folder first (as the
// compiler looks for a quoted include), otherwise every file whose path ends with it.
std::vector<std::string> candidates(const Tree& tree, const std::string& file,
                                    const std::string& include) {
  const std::string beside =
      (fs::path(file).parent_path() / include).lexically_normal().generic_string();
  if (tree.owner.contains(beside)) return {beside};
  std::vector<std::string> found;
  for (const std::string& f : tree.files) {
    if (f.size() > include.size() && f.ends_with(include) &&
        f[f.size() - include.size() - 1] == '/') {
      found.push_back(f);
    }
  }
  return found;
}

std::string join(const std::set<std::string>& names) {
  std::string text;
  for (const std::string& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}

}  // namespace

std::vector<Component> parse_components(const std::string& text) {
  std::vector<Component> components;
  std::set<std::string> declared;
  int number = 0;
  for (const std::string& line : split(text, '\n')) {
    ++number;
    const std::size_t first = line.find('|');
    const std::size_t second = first == std::string::npos ? first : line.find('|', first + 1);
    if (second == std::string::npos || first == 0) {
      throw std::runtime_error("components line " + std::to_string(number) +
                               ": expected 'name|paths|dependencies', got '" + line + "'");
    }
    Component c{line.substr(0, first), split(line.substr(first + 1, second - first - 1), ','),
                split(line.substr(second + 1), ',')};
    for (const std::string& d : c.depends) {
      if (!declared.contains(d)) {
        throw std::runtime_error("components line " + std::to_string(number) + ": '" + c.name +
                                 "' depends on '" + d + "', which is not declared before it");
      }
    }
    declared.insert(c.name);
    components.push_back(std::move(c));
  }
  return components;
}

CheckResult check_include_direction(const fs::path& root,
                                    const std::vector<Component>& components) {
  std::map<std::string, const Component*> by_name;
  for (const Component& c : components) by_name[c.name] = &c;
  const Tree tree = scan(root, components);
  static const std::regex kInclude(R"re(^\s*#\s*include\s*"([^"]+)")re");
  CheckResult result;
  for (const std::string& file : tree.files) {
    ++result.files;
    const std::string& own = tree.owner.at(file);
    if (own.empty()) {
      result.violations.push_back(
          {file, 0, "",
           file + ": belongs to no component (declare it in cmake/ComponentOrder.cmake)"});
      continue;
    }
    const std::set<std::string> allowed = reachable(own, by_name);
    std::ifstream in(root / file);
    std::string text;
    int line_number = 0;
    while (std::getline(in, text)) {
      ++line_number;
      std::smatch match;
      if (!std::regex_search(text, match, kInclude)) continue;
      const std::string include = match[1];
      const std::vector<std::string> found = candidates(tree, file, include);
      if (found.empty()) continue;  // a header from outside the tree
      ++result.includes;
      const bool ok = std::any_of(found.begin(), found.end(), [&](const std::string& f) {
        return allowed.contains(tree.owner.at(f));
      });
      if (ok) continue;
      const std::string& target = tree.owner.at(found.front());
      result.violations.push_back({file, line_number, include,
                                   file + ":" + std::to_string(line_number) + ": #include \"" +
                                       include + "\" is " + found.front() + " of component '" +
                                       target + "', which '" + own + "' does not depend on ('" +
                                       own + "' may include from: " + join(allowed) +
                                       "; the order is cmake/ComponentOrder.cmake)"});
    }
  }
  return result;
}

}  // namespace nanoservo::layout
