#include "sim/output_directory.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "core/errors.hpp"

namespace arena {
namespace fs = std::filesystem;
namespace {

// <basename>_<digits>.hdf5, as Simulation names its snapshots, or the two failure diagnostics.
bool is_snapshot_of(const std::string& name, const std::string& basename) {
  std::string rest = name;
  if (rest.size() > 4 && rest.ends_with(".tmp")) rest.resize(rest.size() - 4);
  const std::string prefix = basename + "_", suffix = ".hdf5";
  if (!rest.starts_with(prefix) || !rest.ends_with(suffix) || rest.size() <= prefix.size() + suffix.size())
    return false;
  const std::string middle = rest.substr(prefix.size(), rest.size() - prefix.size() - suffix.size());
  if (middle == "failed" || middle == "last_good") return true;
  return std::all_of(middle.begin(), middle.end(), [](unsigned char c) { return std::isdigit(c); });
}

// Whether `dir` exists as a writable directory or could be created: its nearest existing
// ancestor is a writable directory. Nothing is created.
bool creatable(const fs::path& dir) {
  std::error_code ec;
  fs::path p = fs::absolute(dir, ec).lexically_normal();
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) return false;
    p = p.parent_path();
  }
  return fs::is_directory(p, ec) && ::access(p.c_str(), W_OK | X_OK) == 0;
}

}  // namespace

std::vector<std::string> existing_run_outputs(const RunConfig& config) {
  std::vector<std::string> found;
  std::error_code ec;
  if (fs::is_directory(config.output_dir, ec)) {
    for (const auto& entry : fs::directory_iterator(config.output_dir, ec)) {
      const std::string name = entry.path().filename().string();
      const bool owned = name == "statistics.txt" || name == "statistics.txt.tmp" || name == "run_summary.json" ||
                         name == "run_summary.json.tmp" || is_snapshot_of(name, config.snapshot_basename);
      if (owned && !entry.is_directory(ec)) found.push_back(entry.path().string());
    }
  }
  for (const char* name : {"restart.bin", "restart.prev.bin", "restart.bin.tmp"}) {
    const auto path = fs::path(config.restart_dir) / name;
    if (fs::is_regular_file(path, ec)) found.push_back(path.string());
  }
  std::sort(found.begin(), found.end());
  return found;
}

void prepare_output_directory(const RunConfig& config) {
  const std::string where = config.parameter_file + ": Snapshots.output_dir '" + config.output_dir + "'";
  std::error_code ec;
  // Every check before the directory is created: bad input writes nothing.
  if (fs::exists(config.output_dir, ec) && !fs::is_directory(config.output_dir, ec))
    throw InputError(where + " exists and is not a directory");
  if (!creatable(config.output_dir)) throw InputError(where + " cannot be created or written");
  // Restart files are written hours into a run: a directory they cannot go to is bad input now.
  if (config.restarts && !creatable(config.restart_dir))
    throw InputError(config.parameter_file + ": Restarts.directory '" + config.restart_dir +
                     "' cannot be created or written");
  const auto earlier = config.resume_from.empty() ? existing_run_outputs(config) : std::vector<std::string>{};
  if (!earlier.empty() && !config.overwrite)
    throw InputError(where + " holds an earlier run's outputs (" + fs::path(earlier.front()).filename().string() +
                     (earlier.size() > 1 ? " and " + std::to_string(earlier.size() - 1) + " more" : "") +
                     "): rerun with --overwrite to replace them, --restart to continue it, or choose another "
                     "output_dir");
  fs::create_directories(config.output_dir, ec);
  if (ec) throw InputError(where + " cannot be created: " + ec.message());
  for (const auto& path : earlier) {
    fs::remove(path, ec);
    if (ec) throw InputError(where + ": cannot remove the earlier run's " + path + ": " + ec.message());
  }
}

}  // namespace arena
