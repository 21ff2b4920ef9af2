#include "diagnostics/run_summary.hpp"

#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace arena {
namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (ch == '\n') {
      out += "\\n";
      continue;
    }
    out += ch;
  }
  return out + "\"";
}

std::string number(double value) {
  if (!std::isfinite(value)) return "null";
  std::ostringstream out;
  out << std::setprecision(10) << value;
  return out.str();
}

}  // namespace

double peak_memory_mb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void write_run_summary(const std::string& path, const RunSummary& s) {
  std::ostringstream out;
  out << "{\n";
  out << "  \"status\": " << quoted(s.status) << ",\n";
  out << "  \"reason\": " << quoted(s.reason) << ",\n";
  out << "  \"scheme\": " << quoted(s.scheme) << ",\n";
  out << "  \"kernel\": " << quoted(s.kernel) << ",\n";
  out << "  \"num_particles\": " << s.num_particles << ",\n";
  out << "  \"threads\": " << s.threads << ",\n";
  out << "  \"git_commit\": " << quoted(s.git_commit) << ",\n";
  out << "  \"parameter_file\": " << quoted(s.parameter_file) << ",\n";
  out << "  \"wall_seconds\": " << number(s.wall_seconds) << ",\n";
  out << "  \"phases\": {";
  bool first = true;
  for (const auto& [name, seconds] : s.phases) {
    out << (first ? "" : ", ") << quoted(name) << ": " << number(seconds);
    first = false;
  }
  out << "},\n";
  out << "  \"steps\": " << s.steps << ",\n";
  out << "  \"particle_updates\": " << s.particle_updates << ",\n";
  out << "  \"pair_interactions\": " << s.pair_interactions << ",\n";
  out << "  \"density_pairs\": " << s.density_pairs << ",\n";
  out << "  \"force_pairs\": " << s.force_pairs << ",\n";
  out << "  \"tree_rebuilds\": " << s.tree_rebuilds << ",\n";
  out << "  \"list_builds\": " << s.list_builds << ",\n";
  out << "  \"h_iterations\": " << s.h_iterations << ",\n";
  out << "  \"vacuum_particles\": " << s.vacuum_particles << ",\n";
  out << "  \"peak_memory_mb\": " << number(s.peak_memory_mb) << ",\n";
  out << "  \"time_end\": " << number(s.time_end) << ",\n";
  out << "  \"time_reached\": " << number(s.time_reached) << ",\n";
  out << "  \"snapshots\": [";
  for (std::size_t i = 0; i < s.snapshots.size(); ++i) out << (i ? ", " : "") << quoted(s.snapshots[i]);
  out << "]\n}\n";
  const std::string temporary = path + ".tmp";
  {
    std::ofstream file(temporary);
    file << out.str();
  }
  std::filesystem::rename(temporary, path);
}

}  // namespace arena
