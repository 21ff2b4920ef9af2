#include "core/parameters.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"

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
  for (const auto& section : file.root_) {
    if (!section.second.IsMap() && !section.second.IsNull())
      throw InputError(origin + ": section '" + section.first.as<std::string>() + "' must be a map of keys");
  }
  return file;
}

ParameterFile ParameterFile::load(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the parameter file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  ParameterFile file = from_string(buffer.str(), path);
  for (const auto& assignment : overrides) {
    const auto eq = assignment.find('=');
    const auto [section, key] = split_key(assignment.substr(0, eq));
    if (eq == std::string::npos || key.empty())
      throw InputError(path + ": --set '" + assignment + "' is not of the form Section.key=value");
    YAML::Node value;
    try {
      value = YAML::Load(assignment.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw InputError(path + ": --set '" + assignment + "': " + e.msg);
    }
    file.root_[section][key] = value;
  }
  return file;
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
  const auto node = find(key);
  double value = default_value;
  if (node) {
    if (!node->IsScalar()) type_error(key, "a number");
    try {
      value = node->as<double>();
    } catch (const YAML::Exception&) {
      type_error(key, "a number");
    }
  }
  record(key, format_double(value));
  return value;
}

double ParameterFile::require_double(const std::string& key) {
  if (!find(key)) throw InputError(path_ + ": missing required key " + key);
  return get_double(key, 0.0);
}

long ParameterFile::get_int(const std::string& key, long default_value) {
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
  if (!find(key)) throw InputError(path_ + ": missing required key " + key);
  return get_string(key, "");
}

std::vector<double> ParameterFile::get_double_list(const std::string& key, const std::vector<double>& default_value) {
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
    } else if (node->IsSequence()) {
      for (const auto& item : *node) {
        try {
          value.push_back(item.as<double>());
        } catch (const YAML::Exception&) {
          type_error(key, "a list of numbers");
        }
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

void ParameterFile::check_unknown() const {
  for (const auto& section : root_) {
    const auto name = section.first.as<std::string>();
    if (!section.second.IsMap()) continue;
    for (const auto& entry : section.second) {
      const auto key = name + "." + entry.first.as<std::string>();
      if (!resolved_.contains(key))
        throw InputError(path_ + ": unknown key " + key + " (docs/parameters.md lists the keys)");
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
