// The template design file and the identified one (design_template.hpp).
#include "nanoservo/identify/fit/design_template.hpp"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace nanoservo::identify {
namespace {

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", v);
  std::string text = buffer;
  // TOML floats need a '.' or an exponent.
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string table_of(const std::string& line) {
  const std::size_t open = line.find_first_not_of(" \t");
  if (open == std::string::npos || line[open] != '[') return {};
  const std::size_t close = line.find(']', open);
  return line.substr(open + 1, close - open - 1);
}

std::string key_of(const std::string& line) {
  const std::size_t start = line.find_first_not_of(" \t");
  const std::size_t eq = line.find('=');
  if (start == std::string::npos || eq == std::string::npos || line[start] == '#') return {};
  std::string key = line.substr(start, eq - start);
  key.erase(key.find_last_not_of(" \t") + 1);
  return key;
}

}  // namespace

DesignTemplate read_design_template(const std::filesystem::path& path) {
  DesignTemplate t;
  t.path = path;
  t.spec = design::model::parse_design_file(path);
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  t.text = text.str();
  return t;
}

DesignTemplate design_template_from_text(const std::string& name, const std::string& text) {
  return {name, text, design::model::parse_design_text(text, name)};
}

FitOptions fit_options_for(const DesignTemplate& t, const ModelStructure& structure) {
  FitOptions o;
  o.structure = structure;
  o.sampling.sample_time_s = 1.0 / t.spec.sampling.rate_hz;
  o.sampling.delay_samples = t.spec.sampling.computation_delay ? 1 : 0;
  o.alpha_s = t.spec.uncertainty.alpha_s;
  return o;
}

std::string identified_design_text(const DesignTemplate& t, const PlantFit& fit,
                                   const std::string& frf_name) {
  const ModelStructure& st = fit.options.structure;
  if (st.order != 3 || st.excess != 3) {
    throw FitRefused(
        "identified.toml: design files take the plant b0/(s³ + a2 s² + a1 s + a0) "
        "of (31), not an order-" +
        std::to_string(st.order) + " plant");
  }
  const std::string template_name = t.path.filename().string();
  std::string source = frf_name;  // inside a TOML basic string
  for (char& c : source) {
    if (c == '"' || c == '\\' || static_cast<unsigned char>(c) < 0x20) c = '_';
  }
  const std::map<std::string, std::map<std::string, std::string>> values{
      {"design",
       {{"name", "\"identified\""},
        {"description", "\"Plant identified from " + source +
                            " by nanoservo identify; weights "
                            "and bounds of " +
                            template_name + "\""}}},
      {"plant",
       {{"a2", number(fit.fitted.a[2])},
        {"a1", number(fit.fitted.a[1])},
        {"a0", number(fit.fitted.a[0])},
        {"b0", number(fit.fitted.b[0])}}},
      {"uncertainty",
       {{"k0", number(fit.weight.k0)},
        {"alpha2", number(fit.weight.alpha2)},
        {"alpha1", number(fit.weight.alpha1)},
        {"alpha0", number(fit.weight.alpha0)}}}};
  std::istringstream in(t.text);
  std::ostringstream out;
  out << "# Written by `nanoservo identify` from " << frf_name << " and the template "
      << template_name << ":\n# [plant] is the fit (fit.json), [uncertainty] the additive bound "
      << "W (40) over its residuals.\n";
  std::string line, table;
  std::size_t replaced = 0;
  while (std::getline(in, line)) {
    if (const std::string header = table_of(line); !header.empty()) table = header;
    const auto in_table = values.find(table);
    const std::string key = key_of(line);
    if (in_table != values.end() && in_table->second.count(key) != 0) {
      line = key + " = " + in_table->second.at(key);
      if (key != "description") ++replaced;  // optional in a design file
    }
    out << line << '\n';
  }
  if (replaced != 9) {
    throw FitRefused(template_name +
                     ": expected [design] name and description, [plant] a2 a1 "
                     "a0 b0 and [uncertainty] k0 alpha2 alpha1 alpha0, one line each");
  }
  (void)design::model::parse_design_text(out.str(), "identified.toml");
  return out.str();
}

}  // namespace nanoservo::identify
