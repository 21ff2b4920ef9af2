#pragma once
// Typed access to a YAML parameter file with SWIFT-like sections ("Section.key"). Every key read
// is recorded with its resolved value, so that snapshots carry the full parameter set, and keys in
// the file that nobody read are reported as unknown.
#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace arena {

class ParameterFile {
 public:
  // Loads `path` and applies `--set Section.key=value` overrides. Throws InputError.
  static ParameterFile load(const std::string& path, const std::vector<std::string>& overrides = {});
  // From YAML text (tests and in-memory use); `origin` names it in error messages.
  static ParameterFile from_string(const std::string& text, const std::string& origin = "<string>");

  // `--set Section.key=value` assignments, applied in order over the file's values.
  void apply_overrides(const std::vector<std::string>& overrides);

  double get_double(const std::string& key, double default_value);
  double require_double(const std::string& key);
  long get_int(const std::string& key, long default_value);
  bool get_bool(const std::string& key, bool default_value);
  std::string get_string(const std::string& key, const std::string& default_value);
  std::string require_string(const std::string& key);
  std::vector<double> get_double_list(const std::string& key, const std::vector<double>& default_value);

  // Throws InputError naming the first key present in the file that no getter asked for, and the
  // read key nearest to it.
  void check_unknown() const;

  const std::map<std::string, std::string>& resolved() const { return resolved_; }
  const std::string& path() const { return path_; }
  // Directory of the file, against which relative paths in it are resolved.
  std::string directory() const;
  std::string resolve_path(const std::string& relative) const;

 private:
  std::optional<YAML::Node> find(const std::string& key) const;
  // The read key nearest to a mistyped one ("" if none is close): "did you mean ...?".
  std::string nearest_known(const std::string& key) const;
  [[noreturn]] void type_error(const std::string& key, const std::string& expected) const;
  void record(const std::string& key, const std::string& value) { resolved_[key] = value; }

  std::string path_;
  YAML::Node root_;
  std::map<std::string, std::string> resolved_;
};

}  // namespace arena
