#pragma once
// Strict reading of one TOML table for the host tools' input files (design files, scenarios).
// Every key read is remembered, so reject_unknown_keys() can name the first key nobody asked
// for, and every failure raises Error with one message naming the file, the table and the key:
//   "file.toml: [weights.w1] gain: must not be zero"
// Error is the caller's exception type (constructible from std::string), so each tool keeps
// its own error class and exit code.
#include <toml++/toml.h>

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace nanoservo::config {

inline std::string format_number(double value) {
  std::ostringstream s;
  s.precision(6);
  s << value;
  return s.str();
}

// Parses text as TOML; a syntax error becomes Error("source:line:column: TOML syntax error: …").
template <class Error>
toml::table parse_toml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << source << ":" << e.source().begin.line << ":" << e.source().begin.column
        << ": TOML syntax error: " << e.description();
    throw Error(msg.str());
  }
}

template <class Error>
class TomlTableReader {
 public:
  // path: the dotted table name ("" for the document root).
  TomlTableReader(const toml::table& table, std::string file, std::string path)
      : table_(&table), file_(std::move(file)), path_(std::move(path)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    std::string where = file_;
    if (!path_.empty()) where += ": [" + path_ + "]";
    const std::string separator = path_.empty() ? ": " : " ";
    throw Error(where + (key.empty() ? "" : separator + key) + ": " + message);
  }

  [[nodiscard]] bool has(const std::string& key) const { return table_->contains(key); }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] const std::string& path() const { return path_; }

  // Numbers: integers are accepted where a number is expected; NaN and inf never are.
  double number_value(const std::string& key) {
    const toml::node* node = take(key);
    if (node == nullptr) fail(key, "missing (a number is required)");
    return as_number(*node, key);
  }
  double number_or(const std::string& key, double fallback) {
    return has(key) ? number_value(key) : fallback;
  }
  double positive(const std::string& key) {
    const double v = number_value(key);
    if (!(v > 0.0)) fail(key, "must be positive, got " + format_number(v));
    return v;
  }
  double positive_or(const std::string& key, double fallback) {
    return has(key) ? positive(key) : fallback;
  }
  double non_negative_or(const std::string& key, double fallback) {
    const double v = number_or(key, fallback);
    if (v < 0.0) fail(key, "must not be negative, got " + format_number(v));
    return v;
  }
  std::optional<double> optional_non_negative(const std::string& key) {
    if (!has(key)) return std::nullopt;
    return non_negative_or(key, 0.0);
  }
  std::vector<double> numbers(const std::string& key) {
    const toml::node* node = take(key);
    if (node == nullptr) fail(key, "missing (an array of numbers is required)");
    const toml::array* array = node->as_array();
    if (array == nullptr) fail(key, "must be an array of numbers");
    std::vector<double> out;
    for (const toml::node& element : *array) out.push_back(as_number(element, key));
    if (out.empty()) fail(key, "must not be empty");
    return out;
  }

  long long integer_value(const std::string& key, long long lo, long long hi) {
    const toml::node* node = take(key);
    if (node == nullptr) fail(key, "missing (an integer is required)");
    if (!node->is_integer()) fail(key, "must be an integer");
    const long long v = node->as_integer()->get();
    if (v < lo || v > hi) {
      fail(key, "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " +
                    std::to_string(v));
    }
    return v;
  }
  long long integer_or(const std::string& key, long long lo, long long hi, long long fallback) {
    return has(key) ? integer_value(key, lo, hi) : fallback;
  }

  bool boolean_or(const std::string& key, bool fallback) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    if (!node->is_boolean()) fail(key, "must be true or false");
    return node->as_boolean()->get();
  }

  std::string string_value(const std::string& key) {
    const toml::node* node = take(key);
    if (node == nullptr) fail(key, "missing (a string is required)");
    if (!node->is_string()) fail(key, "must be a string");
    return node->as_string()->get();
  }
  std::string string_or(const std::string& key, const std::string& fallback) {
    return has(key) ? string_value(key) : fallback;
  }
  std::string one_of(const std::string& key, const std::string& fallback,
                     const std::set<std::string>& allowed) {
    const std::string v = string_or(key, fallback);
    if (allowed.count(v) == 0) fail(key, "'" + v + "' is not one of " + list(allowed));
    return v;
  }
  // A non-empty array whose every element is one of `allowed`.
  std::vector<std::string> strings_or(const std::string& key, std::vector<std::string> fallback,
                                      const std::set<std::string>& allowed) {
    const toml::node* node = take(key);
    if (node == nullptr) return fallback;
    const toml::array* array = node->as_array();
    if (array == nullptr || array->empty()) fail(key, "must be a non-empty array of strings");
    std::vector<std::string> out;
    for (const toml::node& element : *array) {
      if (!element.is_string()) fail(key, "must be an array of strings");
      const std::string v = element.as_string()->get();
      if (allowed.count(v) == 0) fail(key, "'" + v + "' is not one of " + list(allowed));
      out.push_back(v);
    }
    return out;
  }

  // A required sub-table, and an optional one.
  TomlTableReader table(const std::string& key) {
    std::optional<TomlTableReader> t = optional_table(key);
    if (!t) fail(key, "missing table [" + child_path(key) + "]");
    return *t;
  }
  std::optional<TomlTableReader> optional_table(const std::string& key) {
    const toml::node* node = take(key);
    if (node == nullptr) return std::nullopt;
    if (!node->is_table()) fail(key, "must be a table");
    return TomlTableReader(*node->as_table(), file_, child_path(key));
  }
  // [[key]] entries; nullptr when absent. Read each with TomlTableReader(entry, file(), key).
  const toml::array* array_of_tables(const std::string& key) {
    const toml::node* node = take(key);
    if (node == nullptr) return nullptr;
    if (!node->is_array_of_tables()) fail(key, "must be an array of tables ([[" + key + "]])");
    return node->as_array();
  }

  // Call when done with the table: every key not read is unknown.
  void reject_unknown_keys() const {
    for (const auto& [key, node] : *table_) {
      const std::string name(key.str());
      if (read_.count(name) == 0) fail(name, "unknown key");
    }
  }

 private:
  const toml::node* take(const std::string& key) {
    read_.insert(key);
    return table_->get(key);
  }
  double as_number(const toml::node& node, const std::string& key) const {
    double v = 0.0;
    if (node.is_floating_point()) {
      v = node.as_floating_point()->get();
    } else if (node.is_integer()) {
      v = static_cast<double>(node.as_integer()->get());
    } else {
      fail(key, "must be a number");
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got " + format_number(v));
    return v;
  }
  [[nodiscard]] std::string child_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  static std::string list(const std::set<std::string>& allowed) {
    std::string out;
    for (const auto& a : allowed) out += (out.empty() ? "" : ", ") + a;
    return out;
  }

  const toml::table* table_;
  std::string file_;
  std::string path_;
  std::set<std::string> read_;
};

}  // namespace nanoservo::config
