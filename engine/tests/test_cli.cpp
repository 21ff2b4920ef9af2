// Bad input gets a one-line error naming the file and the field, exit code 1 and nothing
// written; a numerical failure exits 2 (DEVELOPERS.md "How work gets done here").
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "cli_helpers.hpp"

using namespace arena;
using namespace arena::test;

namespace {

struct Case {
  std::string dir, params, ic, output;
};

Case make_case(const std::string& name, const std::string& extra_yaml = "", bool periodic = true) {
  Case c;
  c.dir = test::temporary_directory(name);
  c.ic = c.dir + "/ic.hdf5";
  c.params = c.dir + "/params.yml";
  c.output = c.dir + "/out";
  std::ofstream(c.params) << "Scheme: {name: du, kernel: cubic-spline}\n"
                          << "TimeIntegration: {time_end: 0.001, dt_max: 0.001}\n"
                          << "InitialConditions: {file_name: ic.hdf5, periodic: " << (periodic ? "true" : "false")
                          << "}\nSnapshots: {basename: snap, output_dir: out}\n"
                          << extra_yaml;
  return c;
}

void expect_input_error(const Case& c, const std::string& must_mention, const std::string& file) {
  const auto outcome = run_arena("run " + c.params);
  EXPECT_EQ(outcome.exit_code, 1) << outcome.stderr_text;
  EXPECT_EQ(count_lines(outcome.stderr_text), 1) << outcome.stderr_text;
  EXPECT_NE(outcome.stderr_text.find(must_mention), std::string::npos) << outcome.stderr_text;
  EXPECT_NE(outcome.stderr_text.find(file), std::string::npos) << outcome.stderr_text;
  EXPECT_FALSE(std::filesystem::exists(c.output)) << "output written despite bad input";
}

}  // namespace

TEST(Cli, ValidRunSucceedsAndWritesSnapshotAndSummary) {
  auto c = make_case("valid");
  write_ic(c.ic);
  const auto outcome = run_arena("run " + c.params + " --threads 2");
  ASSERT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
  EXPECT_TRUE(std::filesystem::exists(c.output + "/snap_0000.hdf5"));
  EXPECT_TRUE(std::filesystem::exists(c.output + "/run_summary.json"));
  EXPECT_FALSE(std::filesystem::exists(c.output + "/snap_0000.hdf5.tmp"));
}

TEST(Cli, ListAndVersion) {
  EXPECT_EQ(run_arena("list").exit_code, 0);
  EXPECT_EQ(run_arena("--version").exit_code, 0);
}

TEST(Cli, BrokenYaml) {
  auto c = make_case("broken", "SPH: {resolution_eta: [1.2\n");
  write_ic(c.ic);
  expect_input_error(c, "broken YAML", c.params);
}

TEST(Cli, UnknownKey) {
  auto c = make_case("unknown", "SPH: {resolution_etta: 1.2}\n");
  write_ic(c.ic);
  expect_input_error(c, "SPH.resolution_etta", c.params);
}

TEST(Cli, WrongType) {
  auto c = make_case("wrongtype", "SPH: {CFL_condition: fast}\n");
  write_ic(c.ic);
  expect_input_error(c, "SPH.CFL_condition", c.params);
}

TEST(Cli, MissingRequiredKey) {
  auto c = make_case("missing");
  write_ic(c.ic);
  std::ofstream(c.params) << "Scheme: {name: du}\nInitialConditions: {file_name: ic.hdf5}\n";
  expect_input_error(c, "TimeIntegration.time_end", c.params);
}

TEST(Cli, UnknownScheme) {
  auto c = make_case("scheme", "");
  write_ic(c.ic);
  const auto outcome = run_arena("run " + c.params + " --set Scheme.name=magic");
  EXPECT_EQ(outcome.exit_code, 1);
  EXPECT_NE(outcome.stderr_text.find("Scheme.name"), std::string::npos);
}

TEST(Cli, MissingIcFile) {
  auto c = make_case("noic");
  expect_input_error(c, "not found", c.ic);
}

TEST(Cli, MissingDataset) {
  auto c = make_case("nomass");
  write_ic(c.ic, [](SnapshotData& d) { std::erase_if(d.fields, [](const auto& f) { return f.name == "Masses"; }); });
  expect_input_error(c, "Masses", c.ic);
}

TEST(Cli, NanVelocity) {
  auto c = make_case("nan");
  write_ic(c.ic, [](SnapshotData& d) { field(d, "Velocities")[4] = std::nan(""); });
  expect_input_error(c, "Velocities", c.ic);
}

TEST(Cli, ZeroMass) {
  auto c = make_case("zeromass");
  write_ic(c.ic, [](SnapshotData& d) { field(d, "Masses")[3] = 0.0; });
  expect_input_error(c, "Masses", c.ic);
}

TEST(Cli, NegativeInternalEnergy) {
  auto c = make_case("negu");
  write_ic(c.ic, [](SnapshotData& d) { field(d, "InternalEnergy")[7] = -1.0; });
  expect_input_error(c, "InternalEnergy", c.ic);
}

TEST(Cli, ParticleOutsideOpenBox) {
  auto c = make_case("outside", "", false);
  write_ic(c.ic, [](SnapshotData& d) { field(d, "Coordinates")[0] = 1.5; });
  expect_input_error(c, "outside", c.ic);
}

TEST(Cli, PeriodicBoxWrapsStrayParticle) {
  auto c = make_case("wrap");
  write_ic(c.ic, [](SnapshotData& d) { field(d, "Coordinates")[0] = 1.02; });
  const auto outcome = run_arena("run " + c.params);
  EXPECT_EQ(outcome.exit_code, 0) << outcome.stderr_text;
}

TEST(Cli, TimeStepBelowDtMinExitsTwo) {
  auto c = make_case("dtmin");
  write_ic(c.ic);
  const auto outcome =
      run_arena("run " + c.params + " --set TimeIntegration.dt_min=0.0005 --set SPH.CFL_condition=1e-5");
  EXPECT_EQ(outcome.exit_code, 2) << outcome.stderr_text;
  EXPECT_NE(outcome.stderr_text.find("dt_min"), std::string::npos) << outcome.stderr_text;
  std::ifstream summary(c.output + "/run_summary.json");
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_NE(text.str().find("\"status\": \"failed\""), std::string::npos);
}

// A numerical failure: exit 2, one line naming the check, the particles and the time, a failed
// summary, and two diagnostic snapshots: the state the check saw and the last good one.
void expect_numerical_failure(const Case& c, const std::string& arguments, const std::string& must_mention) {
  const auto outcome = run_arena("run " + c.params + " " + arguments);
  EXPECT_EQ(outcome.exit_code, 2) << outcome.stderr_text;
  EXPECT_EQ(count_lines(outcome.stderr_text), 1) << outcome.stderr_text;
  EXPECT_NE(outcome.stderr_text.find(must_mention), std::string::npos) << outcome.stderr_text;
  EXPECT_NE(outcome.stderr_text.find(" at t = "), std::string::npos) << outcome.stderr_text;
  const auto summary = read_text(c.output + "/run_summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find(must_mention), std::string::npos) << summary;
  const auto failed = snapshot_bytes(c.output + "/snap_failed.hdf5");
  const auto last_good = snapshot_bytes(c.output + "/snap_last_good.hdf5");
  EXPECT_FALSE(failed.datasets.empty());
  EXPECT_FALSE(last_good.datasets.empty());
  EXPECT_EQ(failed.datasets.size(), last_good.datasets.size());
  EXPECT_FALSE(failed == last_good) << "the last good state should be the one before the failing step";
  for (const auto& entry : std::filesystem::directory_iterator(c.output))
    EXPECT_NE(entry.path().extension(), ".tmp") << entry.path();
}

TEST(Cli, HugeInternalEnergyFailsTheAccelerationCheckNamingTheParticles) {
  auto c = make_case("hugeu");
  write_ic(c.ic, [](SnapshotData& d) { field(d, "InternalEnergy")[100] = 1e307; });
  expect_numerical_failure(c, "", "acceleration not finite for");
  const auto outcome = read_text(c.output + "/run_summary.json");
  EXPECT_NE(outcome.find("particles (ids "), std::string::npos) << outcome;
}

TEST(Cli, EnergyDriftBeyondTheBoundExitsTwo) {
  auto c = make_case("edrift", "Health: {max_energy_drift: 1.0e-13}\n");
  write_ic(c.ic, {}, stirred_box(6));
  expect_numerical_failure(c, "--set TimeIntegration.time_end=0.05", "total energy drifted");
}

TEST(Cli, MassDriftBeyondTheBoundExitsTwo) {
  // A hot spot puts neighbours on different steps, where MFV's one-sided fluxes exchange mass
  // unequally (docs/physics.md 2.7).
  auto c = make_case("mdrift", "Health: {max_mass_drift: 1.0e-12}\n");
  write_ic(c.ic, {}, stirred_box(6, 300.0));
  expect_numerical_failure(c, "--set TimeIntegration.time_end=0.05 --set Scheme.name=gizmo-mfv", "total mass drifted");
}
