#pragma once
// The table of every parameter key the engine reads: section, key, type, default and meaning.
// ParameterFile's getters validate every read against it (a key read but not listed, read with
// another type, or with another default is an engine bug: std::logic_error), so the table cannot
// drift from the code; `arena params --markdown` prints it and docs/parameters.md is that output
// (engine/tests/test_docs.cpp compares them).
#include <string>
#include <string_view>
#include <vector>

namespace arena {

enum class ParameterType { number, integer, boolean, string, number_list };

struct ParameterSpec {
  std::string_view section, name;  // "SPH", "CFL_condition"
  ParameterType type;
  // The default as the getter's value prints (numbers compare by value: "1e-4" == 0.0001).
  // Empty for a required key; `computed` defaults are described, not compared (they depend on
  // the scheme or on another key).
  std::string_view default_text;
  std::string_view meaning;
  bool computed = false;
  std::string key() const { return std::string(section) + "." + std::string(name); }
  bool required() const { return default_text.empty(); }
};

const std::vector<ParameterSpec>& parameter_registry();
// The entry of "Section.key" (or SWIFT's "Section:key"), or nullptr.
const ParameterSpec* find_parameter(std::string_view key);
std::string_view type_name(ParameterType type);
// The table as Markdown (`arena params --markdown`).
std::string parameters_markdown();

}  // namespace arena
