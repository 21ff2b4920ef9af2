#include "core/parameters.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "core/errors.hpp"
#include "core/parameter_registry.hpp"
#include "core/swift_parameters.hpp"

namespace arena {
namespace {

// "Section.key" or SWIFT's "Section:key" -> {section, key}.
std::pair<std::string, std::string> split_key(const std::string& key) {
  const auto pos = key.find_first_of(".:");
  if (pos == std::string::npos) return {key, ""};
  return {key.substr(0, pos), key.substr(pos + 1)};
}

std::string format_double(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

// Levenshtein distance, case-insensitive: how far a mistyped key is from a known one.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const bool same =
          std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string line_of(const YAML::Node& node) {
  const auto mark = node.Mark();
  return mark.line >= 0 ? " (line " + std::to_string(mark.line + 1) + ")" : "";
}

// Keys are plain names, and a name given twice is an error: yaml-cpp would silently keep the first.
void check_keys(const YAML::Node& map, const std::string& origin, const std::string& prefix) {
  std::map<std::string, YAML::Node> seen;
  for (const auto& entry : map) {
    if (!entry.first.IsScalar())
      throw InputError(origin + line_of(entry.first) + ": keys must be plain names" +
                       (prefix.empty() ? "" : " in section '" + prefix + "'"));
    const std::string name = entry.first.Scalar();
    const std::string full = prefix.empty() ? name : prefix + "." + name;
    if (const auto first = seen.find(name); first != seen.end())
      throw InputError(origin + line_of(entry.first) + ": " + full + " is given twice" +
                       (first->second.Mark().line >= 0
                            ? " (first at line " + std::to_string(first->second.Mark().line + 1) + ")"
                            : ""));
    seen.emplace(name, entry.first);
  }
}

// Every key a getter reads is listed in core/parameter_registry.cpp with this type, requiredness and
// default (the table docs/parameters.md prints): a read the table does not match is a bug of the
// engine, not of the input, so it is a logic_error (exit 1 naming the key), caught by any test run.
void check_registered(const std::string& key, ParameterType type, bool required, const std::string& default_text,
                      const double* default_number = nullptr) {
  const ParameterSpec* spec = find_parameter(key);
  const std::string where = " (core/parameter_registry.cpp)";
  if (!spec)
    throw std::logic_error("the engine reads parameter " + key + ", which the key table does not list" + where);
  if (spec->type != type)
    throw std::logic_error("parameter " + key + " is read as " + std::string(type_name(type)) + ", listed as " +
                           std::string(type_name(spec->type)) + where);
  if (spec->required() != required)
    throw std::logic_error("parameter " + key + " is read as " + (required ? "required" : "optional") +
                           ", listed otherwise" + where);
  if (required || spec->computed) return;
  const std::string listed(spec->default_text);
  const bool same = default_number ? std::strtod(listed.c_str(), nullptr) == *default_number : listed == default_text;
  if (!same)
    throw std::logic_error("parameter " + key + " has the default " + default_text + " in the code, " + listed +
                           " in the key table" + where);
}

// True while require_double / require_string read through get_double / get_string: the key was
// checked as required, and the getter must not check it again as optional.
thread_local bool required_read = false;
struct RequiredRead {
  RequiredRead() { required_read = true; }
  ~RequiredRead() { required_read = false; }
};

// A parameter file is small text; a device, a directory or a huge file is a wrong path.
constexpr std::uintmax_t max_parameter_file_bytes = 16u << 20;

}  // namespace

ParameterFile ParameterFile::from_string(const std::string& text, const std::string& origin) {
  ParameterFile file;
  file.path_ = origin;
  try {
    file.root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(origin + ": broken YAML at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (file.root_.IsNull()) file.root_ = YAML::Node(YAML::NodeType::Map);
  if (!file.root_.IsMap()) throw InputError(origin + ": the top level must be a map of sections");
  check_keys(file.root_, origin, "");
  for (const auto& section : file.root_) {
    if (!section.second.IsMap() && !section.second.IsNull())
      throw InputError(origin + line_of(section.first) + ": section '" + section.first.Scalar() +
                       "' must be a map of keys");
    if (section.second.IsMap()) check_keys(section.second, origin, section.first.Scalar());
  }
  return file;
}

ParameterFile ParameterFile::load(const std::string& path, const std::vector<std::string>& overrides) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(path + ": parameter file not found");
  if (fs::is_directory(status)) throw InputError(path + ": is a directory, not a parameter file");
  if (fs::is_regular_file(status) && fs::file_size(path, ec) > max_parameter_file_bytes)
    throw InputError(path + ": larger than 16 MiB, not a parameter file");
  if (!fs::is_regular_file(status) && !fs::is_fifo(status))
    throw InputError(path + ": not a regular file, not a parameter file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the parameter file");
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_parameter_file_bytes) throw InputError(path + ": larger than 16 MiB, not a parameter file");
  }
  if (in.bad()) throw InputError(path + ": cannot read the parameter file");
  ParameterFile file = from_string(text, path);
  file.apply_overrides(overrides);
  swift::translate(file.root_, path, file.directory());  // SWIFT's spellings (core/swift_parameters.hpp)
  return file;
}

void ParameterFile::apply_overrides(const std::vector<std::string>& overrides) {
  for (const auto& assignment : overrides) {
    const auto eq = assignment.find('=');
    const auto [section, key] = split_key(assignment.substr(0, eq));
    if (eq == std::string::npos || key.empty() || section.empty())
      throw InputError(path_ + ": --set '" + assignment + "' is not of the form Section.key=value");
    YAML::Node value;
    try {
      value = YAML::Load(assignment.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError(path_ + ": --set '" + assignment + "': " + e.msg);
    }
    if (root_[section] && !root_[section].IsMap() && !root_[section].IsNull())
      throw InputError(path_ + ": --set '" + assignment + "': section " + section + " is not a map");
    root_[section][key] = value;
  }
}

std::optional<YAML::Node> ParameterFile::find(const std::string& key) const {
  const auto [section, name] = split_key(key);
  const YAML::Node sec = root_[section];
  if (!sec || !sec.IsMap()) return std::nullopt;
  const YAML::Node node = sec[name];
  if (!node || node.IsNull()) return std::nullopt;
  return node;
}

void ParameterFile::type_error(const std::string& key, const std::string& expected) const {
  const auto node = find(key);
  std::string got = "?";
  if (node && node->IsScalar())
    got = node->Scalar();
  else if (node && node->IsSequence())
    got = "a list";
  else if (node && node->IsMap())
    got = "a map";
  throw InputError(path_ + ": " + key + " must be " + expected + ", got '" + got + "'");
}

double ParameterFile::get_double(const std::string& key, double default_value) {
  if (!required_read) check_registered(key, ParameterType::number, false, format_double(default_value), &default_value);
  const auto node = find(key);
  double value = default_value;
  if (node) {
    if (!node->IsScalar()) type_error(key, "a number");
    try {
      value = node->as<double>();
    } catch (const YAML::Exception&) {
      type_error(key, "a number");
    }
    if (!std::isfinite(value)) type_error(key, "a finite number");
  }
  record(key, format_double(value));
  return value;
}

double ParameterFile::require_double(const std::string& key) {
  check_registered(key, ParameterType::number, true, "");
  if (!find(key)) throw InputError(path_ + ": missing required key " + key);
  const RequiredRead checked;
  return get_double(key, 0.0);
}

long ParameterFile::get_int(const std::string& key, long default_value) {
  check_registered(key, ParameterType::integer, false, std::to_string(default_value));
  const auto node = find(key);
  long value = default_value;
  if (node) {
    if (!node->IsScalar()) type_error(key, "an integer");
    try {
      value = node->as<long>();
    } catch (const YAML::Exception&) {
      type_error(key, "an integer");
    }
  }
  record(key, std::to_string(value));
  return value;
}

bool ParameterFile::get_bool(const std::string& key, bool default_value) {
  check_registered(key, ParameterType::boolean, false, default_value ? "true" : "false");
  const auto node = find(key);
  bool value = default_value;
  if (node) {
    if (!node->IsScalar()) type_error(key, "true or false");
    const std::string& text = node->Scalar();
    if (text == "1")
      value = true;
    else if (text == "0")
      value = false;
    else {
      try {
        value = node->as<bool>();
      } catch (const YAML::Exception&) {
        type_error(key, "true or false");
      }
    }
  }
  record(key, value ? "true" : "false");
  return value;
}

std::string ParameterFile::get_string(const std::string& key, const std::string& default_value) {
  if (!required_read) check_registered(key, ParameterType::string, false, default_value);
  const auto node = find(key);
  std::string value = default_value;
  if (node) {
    if (!node->IsScalar()) type_error(key, "a string");
    value = node->Scalar();
  }
  record(key, value);
  return value;
}

std::string ParameterFile::require_string(const std::string& key) {
  check_registered(key, ParameterType::string, true, "");
  if (!find(key)) throw InputError(path_ + ": missing required key " + key);
  const RequiredRead checked;
  return get_string(key, "");
}

std::vector<double> ParameterFile::get_double_list(const std::string& key, const std::vector<double>& default_value) {
  std::string listed = "[";
  for (std::size_t i = 0; i < default_value.size(); ++i) listed += (i ? ", " : "") + format_double(default_value[i]);
  check_registered(key, ParameterType::number_list, false, listed + "]");
  const auto node = find(key);
  std::vector<double> value = default_value;
  if (node) {
    value.clear();
    if (node->IsScalar()) {
      try {
        value.push_back(node->as<double>());
      } catch (const YAML::Exception&) {
        type_error(key, "a list of numbers");
      }
      if (!std::isfinite(value.back())) type_error(key, "a list of finite numbers");
    } else if (node->IsSequence()) {
      for (const auto& item : *node) {
        try {
          value.push_back(item.as<double>());
        } catch (const YAML::Exception&) {
          type_error(key, "a list of numbers");
        }
        if (!std::isfinite(value.back())) type_error(key, "a list of finite numbers");
      }
    } else {
      type_error(key, "a list of numbers");
    }
  }
  std::string text = "[";
  for (std::size_t i = 0; i < value.size(); ++i) text += (i ? ", " : "") + format_double(value[i]);
  record(key, text + "]");
  return value;
}

std::string ParameterFile::nearest_known(const std::string& key) const {
  std::string best;
  std::size_t best_distance = std::string::npos;
  for (const auto& [known, value] : resolved_) {
    const std::size_t d = edit_distance(key, known);
    if (d < best_distance) best_distance = d, best = known;
  }
  // Close enough to be a typo (a third of the key), or the known key's section with a truncated name.
  const auto [section, name] = split_key(key);
  const bool typo = best_distance <= std::max<std::size_t>(2, key.size() / 3);
  if (typo) return best;
  for (const auto& [known, value] : resolved_) {
    const auto [known_section, known_name] = split_key(known);
    if (known_section == section && !name.empty() && known_name.rfind(name, 0) == 0) return known;
  }
  return "";
}

void ParameterFile::check_unknown() const {
  for (const auto& section : root_) {
    const auto name = section.first.Scalar();
    if (!section.second.IsMap()) continue;
    for (const auto& entry : section.second) {
      const auto key = name + "." + entry.first.Scalar();
      if (resolved_.contains(key)) continue;
      const auto suggestion = nearest_known(key);
      throw InputError(path_ + line_of(entry.first) + ": unknown key " + key +
                       (suggestion.empty() ? "" : " (did you mean " + suggestion + "?)") +
                       " (docs/parameters.md lists the keys)");
    }
  }
}

std::string ParameterFile::directory() const {
  const auto parent = std::filesystem::path(path_).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

std::string ParameterFile::resolve_path(const std::string& relative) const {
  const std::filesystem::path p(relative);
  if (p.is_absolute()) return p.string();
  return (std::filesystem::path(directory()) / p).lexically_normal().string();
}

}  // namespace arena
