// Docs that cannot drift: docs/parameters.md holds the engine's own key table (`arena params
// --markdown`, core/parameter_registry.hpp), the table lists exactly the keys the schemes read,
// and docs/formats.md lists exactly the keys of a real run's run_summary.json.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "cli_helpers.hpp"
#include "core/parameter_registry.hpp"
#include "hydro/anarchy_pu.hpp"
#include "hydro/density_sph.hpp"
#include "hydro/gizmo/gizmo_mfm.hpp"
#include "hydro/gizmo/gizmo_mfv.hpp"
#include "hydro/pressure_energy.hpp"
#include "sim/run_config.hpp"

using namespace arena;
using namespace arena::test;

namespace {

std::string doc(const std::string& name) { return read_text(std::string(ARENA_SOURCE_DIR) + "/docs/" + name); }

// The text between the marker lines "<!-- BEGIN what -->" and "<!-- END what -->".
std::string between_markers(const std::string& text, const std::string& what) {
  const std::string begin = "<!-- BEGIN " + what + " -->\n", end = "<!-- END " + what + " -->";
  const auto b = text.find(begin), e = text.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) return "(markers '" + what + "' not found)";
  return text.substr(b + begin.size(), e - b - begin.size());
}

// The `key` cells (first column) of a Markdown table.
std::set<std::string> first_column_keys(const std::string& table) {
  std::set<std::string> keys;
  std::istringstream lines(table);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const auto close = line.find('`', 3);
    keys.insert(line.substr(3, close - 3));
  }
  return keys;
}

template <class S>
void read_keys(const std::string& scheme, std::set<std::string>& keys) {
  auto file = ParameterFile::from_string(
      "Scheme: {name: " + scheme + "}\nTimeIntegration: {time_end: 1}\nInitialConditions: {file_name: ic.hdf5}\n");
  read_run_config(file);
  S::read_params(file);
  for (const auto& [key, value] : file.resolved()) keys.insert(key);
}

}  // namespace

TEST(Docs, ParametersMdIsTheEnginesKeyTable) {
  EXPECT_EQ(between_markers(doc("parameters.md"), "arena params --markdown"), parameters_markdown())
      << "docs/parameters.md differs from the engine's key table: /usr/bin/python3 -m toolbox.docs rewrites it";
}

TEST(Docs, KeyTableListsExactlyTheKeysTheSchemesRead) {
  std::set<std::string> read, listed;
  read_keys<DensityEnergy>("du", read);
  read_keys<DensityEntropy>("da", read);
  read_keys<PressureEnergy>("pu", read);
  read_keys<AnarchyPu>("anarchy-pu", read);
  read_keys<GizmoMfm>("gizmo-mfm", read);
  read_keys<GizmoMfv>("gizmo-mfv", read);
  for (const auto& p : parameter_registry()) EXPECT_TRUE(listed.insert(p.key()).second) << p.key() << " listed twice";
  EXPECT_EQ(read, listed);
}

TEST(Docs, AKeyReadAgainstTheTableIsAnEngineBug) {
  auto file = ParameterFile::from_string("SPH: {CFL_condition: 0.2}\n");
  EXPECT_THROW(file.get_double("SPH.not_a_key", 1.0), std::logic_error);
  EXPECT_THROW(file.get_bool("SPH.CFL_condition", true), std::logic_error);          // listed as a number
  EXPECT_THROW(file.get_double("SPH.CFL_condition", 0.3), std::logic_error);         // listed default 0.1
  EXPECT_THROW(file.get_double("TimeIntegration.time_end", 1.0), std::logic_error);  // listed as required
  EXPECT_DOUBLE_EQ(file.get_double("SPH.CFL_condition", 0.1), 0.2);
  EXPECT_DOUBLE_EQ(file.get_double("SPH.h_tolerance", 1e-4), 1e-4);  // "1e-4" in the table, by value
}

// A tiny real run of each of two schemes (GIZMO with gravity; DU writing a restart file after
// every step: together every phase runs): the summary's keys, and "phases.<name>" for the phases
// of both, against the table of docs/formats.md.
TEST(Docs, FormatsMdListsTheRunSummarysKeys) {
  const auto documented = first_column_keys(between_markers(doc("formats.md"), "run_summary.json keys"));
  ASSERT_FALSE(documented.empty()) << "no run_summary.json key table in docs/formats.md";
  std::set<std::string> top_level, phases, documented_top, documented_phases;
  for (const auto& key : documented) (key.rfind("phases.", 0) == 0 ? documented_phases : documented_top).insert(key);
  for (const std::string scheme : {"du", "gizmo-mfm"}) {
    const auto dir = temporary_directory("docs-" + scheme);
    write_ic(dir + "/ic.hdf5");
    std::ofstream(dir + "/params.yml") << "Scheme: {name: " << scheme << ", kernel: cubic-spline}\n"
                                       << "TimeIntegration: {time_end: 0.002, dt_max: 0.001}\n"
                                       << "InitialConditions: {file_name: ic.hdf5, periodic: "
                                       << (scheme == "du" ? "true" : "false") << "}\n"
                                       << "Gravity: {enabled: " << (scheme == "du" ? "false" : "true") << "}\n"
                                       << "Restarts: {delta_wall_seconds: " << (scheme == "du" ? "0" : "1800") << "}\n"
                                       << "Snapshots: {output_dir: out}\n";
    const auto outcome = run_arena("run " + dir + "/params.yml --threads 1");
    ASSERT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
    const auto summary = nlohmann::json::parse(read_text(dir + "/out/run_summary.json"));
    top_level.clear();
    for (const auto& [key, value] : summary.items()) top_level.insert(key);
    EXPECT_EQ(top_level, documented_top) << scheme;
    for (const auto& [key, value] : summary.at("phases").items()) phases.insert("phases." + key);
  }
  EXPECT_EQ(phases, documented_phases);
}
