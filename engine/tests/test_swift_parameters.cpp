// SWIFT's parameter files read here unchanged (core/swift_parameters.hpp, docs/parameters.md
// "SWIFT parameter files"): SWIFT's spellings map onto this engine's keys, keys with no meaning
// here are dropped with one warning line, a key neither code knows is still an error.
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.hpp"
#include "core/parameters.hpp"
#include "core/swift_parameters.hpp"
#include "sim/run_config.hpp"
#include "temporary_directory.hpp"

using namespace arena;

namespace {

const std::string swift_data = std::string(ARENA_SOURCE_DIR) + "/engine/tests/data/swift/";

// Loads `path` with the overrides, capturing what the loading logs.
struct Loaded {
  ParameterFile file;
  std::string log;
};
Loaded load_logged(const std::string& path, const std::vector<std::string>& overrides = {}) {
  std::ostringstream log;
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(log);
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", sink));
  try {
    auto file = ParameterFile::load(path, overrides);
    spdlog::set_default_logger(previous);
    return {std::move(file), log.str()};
  } catch (...) {
    spdlog::set_default_logger(previous);
    throw;
  }
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string dir = test::temporary_directory("swift-params");
  std::ofstream(dir + "/" + name) << text;
  return dir + "/" + name;
}

int lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

}  // namespace

TEST(SwiftParameters, SedovFileMapsOntoTheEngineKeys) {
  auto [file, log] = load_logged(swift_data + "sedov.yml");
  const RunConfig c = read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());  // every key left is one the engine reads
  EXPECT_DOUBLE_EQ(c.time_end, 5e-2);
  EXPECT_DOUBLE_EQ(c.dt_min, 1e-9);
  EXPECT_DOUBLE_EQ(c.dt_max, 1e-2);
  EXPECT_EQ(c.snapshot_basename, "sedov");
  EXPECT_DOUBLE_EQ(c.output_delta_time, 1e-2);  // time_first = time_begin: every 1e-2 from the start
  EXPECT_TRUE(c.output_list.empty());
  EXPECT_EQ(c.snapshot_compression, 1);
  EXPECT_DOUBLE_EQ(c.statistics_delta_time, 1e-3);
  EXPECT_DOUBLE_EQ(c.h_solver.eta, 1.2348);
  EXPECT_DOUBLE_EQ(c.cfl, 0.1);
  EXPECT_TRUE(c.periodic);  // periodic: 1
  EXPECT_DOUBLE_EQ(c.smoothing_length_scaling, 3.33);
  EXPECT_EQ(c.ic_file, swift_data + "sedov.hdf5");
  EXPECT_DOUBLE_EQ(c.units.mass_in_cgs, 1.0);
  EXPECT_DOUBLE_EQ(c.units.time_in_cgs, 1.0);
  // One warning line, naming the dropped section.
  EXPECT_EQ(lines(log), 1) << log;
  EXPECT_NE(log.find("warning"), std::string::npos) << log;
  EXPECT_NE(log.find("CSDS"), std::string::npos) << log;
}

TEST(SwiftParameters, SodFileDropsEveryEagleSectionInOneLine) {
  auto [file, log] = load_logged(swift_data + "sodShock.yml");
  read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
  EXPECT_EQ(lines(log), 1) << log;
  for (const char* section : {"EAGLEChemistry", "EAGLECooling", "EAGLEStarFormation", "EAGLEEntropyFloor"})
    EXPECT_NE(log.find(section), std::string::npos) << log;
}

TEST(SwiftParameters, GreshoFileDropsTheScheduler) {
  auto [file, log] = load_logged(swift_data + "gresho.yml");
  const RunConfig c = read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
  EXPECT_DOUBLE_EQ(c.time_end, 1.0);
  EXPECT_NE(log.find("Scheduler"), std::string::npos) << log;
  EXPECT_EQ(lines(log), 1) << log;
}

TEST(SwiftParameters, EvrardGravityMapsOntoTheTreeAndItsCriterion) {
  auto [file, log] = load_logged(swift_data + "evrard.yml");
  const RunConfig c = read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
  EXPECT_TRUE(log.empty()) << log;  // nothing in it lacks a meaning here
  EXPECT_FALSE(c.gravity);          // as SWIFT: gravity needs --self-gravity
  EXPECT_FALSE(c.periodic);
  EXPECT_DOUBLE_EQ(c.gravity_G, 1.0);  // PhysicalConstants:G
  EXPECT_DOUBLE_EQ(c.gravity_eta, 0.025);
  EXPECT_DOUBLE_EQ(c.gravity_theta, 0.7);                 // theta_cr
  EXPECT_DOUBLE_EQ(c.gravity_relative_tolerance, 0.001);  // epsilon_fmm of MAC: adaptive
  EXPECT_DOUBLE_EQ(c.gravity_softening, 0.001);           // max_physical_baryon_softening
  EXPECT_DOUBLE_EQ(c.dt_max, 1e-3);
  auto with_gravity = ParameterFile::load(swift_data + "evrard.yml", {"Gravity.enabled=true"});
  EXPECT_TRUE(read_run_config(with_gravity).gravity);
}

TEST(SwiftParameters, NewtonsConstantInTheInternalUnitsWithoutPhysicalConstants) {
  const auto path = write_file("g.yml",
                               "InternalUnitSystem: {UnitMass_in_cgs: 2.0e33, UnitLength_in_cgs: 3.0e21, "
                               "UnitVelocity_in_cgs: 1.0e5, UnitCurrent_in_cgs: 1, UnitTemp_in_cgs: 1}\n"
                               "TimeIntegration: {time_end: 1}\nInitialConditions: {file_name: ic.hdf5}\n"
                               "Gravity: {eta: 0.025, MAC: geometric, theta_cr: 0.5, "
                               "max_physical_baryon_softening: 0.01}\n");
  auto file = ParameterFile::load(path);
  const RunConfig c = read_run_config(file);
  const double t = 3.0e21 / 1.0e5;
  EXPECT_NEAR(c.gravity_G, 6.67430e-8 * 2.0e33 * t * t / 2.7e64, 1e-12 * c.gravity_G);
  EXPECT_DOUBLE_EQ(c.gravity_theta, 0.5);
  EXPECT_DOUBLE_EQ(c.gravity_relative_tolerance, 0.0);  // geometric: no relative criterion
  EXPECT_DOUBLE_EQ(c.units.time_in_cgs, t);
  EXPECT_DOUBLE_EQ(c.units.length_in_cgs, 3.0e21);
}

TEST(SwiftParameters, RestartsAndRegularOutputsFromALaterFirstTime) {
  const auto path = write_file("r.yml",
                               "TimeIntegration: {time_begin: 0, time_end: 0.35}\n"
                               "InitialConditions: {file_name: ic.hdf5}\n"
                               "Snapshots: {basename: out, time_first: 0.1, delta_time: 0.1, subdir: snaps}\n"
                               "Restarts: {enable: 0, delta_hours: 0.5, subdir: rs, basename: swift}\n");
  auto [file, log] = load_logged(path);
  const RunConfig c = read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
  EXPECT_FALSE(c.restarts);
  EXPECT_DOUBLE_EQ(c.restart_delta_wall_seconds, 1800.0);
  EXPECT_EQ(c.restart_dir, file.directory() + "/rs");
  EXPECT_EQ(c.output_dir, file.directory() + "/snaps");
  EXPECT_DOUBLE_EQ(c.output_delta_time, 0.0);
  ASSERT_EQ(c.output_list.size(), 3u);  // 0.1, 0.2, 0.3 (the end, 0.35, is always written)
  EXPECT_DOUBLE_EQ(c.output_list[0], 0.1);
  EXPECT_DOUBLE_EQ(c.output_list[2], 0.1 + 2 * 0.1);
  EXPECT_NE(log.find("Restarts:basename"), std::string::npos) << log;
}

TEST(SwiftParameters, OutputListFromSwiftsFile) {
  const auto path = write_file("o.yml",
                               "TimeIntegration: {time_end: 1}\nInitialConditions: {file_name: ic.hdf5}\n"
                               "Snapshots: {time_first: 0, delta_time: 0.5, output_list_on: 1, "
                               "output_list: times.txt}\n");
  const auto dir = std::filesystem::path(path).parent_path().string();
  std::ofstream(dir + "/times.txt") << "# Time, Select Output\n0.125, Default\n0.5, Default\n\n";
  auto file = ParameterFile::load(path);
  const RunConfig c = read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
  EXPECT_EQ(c.output_list, (std::vector<double>{0.125, 0.5}));
  EXPECT_DOUBLE_EQ(c.output_delta_time, 0.0);  // SWIFT ignores the regular outputs with a list

  std::ofstream(dir + "/times.txt") << "# Redshift\n1.0\n";
  try {
    ParameterFile::load(path);
    FAIL() << "a redshift list ran without cosmology";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("times.txt"), std::string::npos) << e.what();
  }
}

TEST(SwiftParameters, UnknownKeysStayErrors) {
  const auto path = write_file("u.yml",
                               "TimeIntegration: {time_end: 1}\nInitialConditions: {file_name: ic.hdf5}\n"
                               "SPH: {resolution_eta: 1.2, CFL_conditon: 0.1}\n");
  auto file = ParameterFile::load(path);
  read_run_config(file);
  try {
    file.check_unknown();
    FAIL() << "a misspelt key passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("SPH.CFL_conditon"), std::string::npos) << e.what();
  }
}

TEST(SwiftParameters, SettingsWithoutAnEquivalentAreRefusedNotIgnored) {
  for (const char* bad : {"SPH: {minimal_temperature: 100}",
                          "InitialConditions: {file_name: ic.hdf5, "
                          "replicate: 2}",
                          "InitialConditions: {file_name: ic.hdf5, shift: [0.5, 0, 0]}"}) {
    const auto path = write_file("d.yml", std::string("TimeIntegration: {time_end: 1}\n") + bad + "\n");
    try {
      ParameterFile::load(path);
      FAIL() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("not supported here"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("d.yml"), std::string::npos) << e.what();
    }
  }
  // SWIFT's defaults do nothing, and are accepted.
  const auto path = write_file("ok.yml",
                               "TimeIntegration: {time_end: 1}\n"
                               "SPH: {minimal_temperature: 0, initial_temperature: 0}\n"
                               "InitialConditions: {file_name: ic.hdf5, replicate: 1, shift: [0, 0, 0]}\n");
  auto file = ParameterFile::load(path);
  read_run_config(file);
  EXPECT_NO_THROW(file.check_unknown());
}

TEST(SwiftParameters, BothSpellingsOfOneSettingIsAnError) {
  const auto path = write_file("b.yml",
                               "TimeIntegration: {time_end: 1}\nInitialConditions: {file_name: ic.hdf5}\n"
                               "Restarts: {enable: 1, enabled: false}\n");
  EXPECT_THROW(ParameterFile::load(path), InputError);
}

TEST(SwiftParameters, DashPIsSwiftsFormOfSet) {
  EXPECT_EQ(swift::set_from_swift_override("SPH:CFL_condition:0.2"), "SPH:CFL_condition=0.2");
  EXPECT_EQ(swift::set_from_swift_override("InitialConditions:file_name:/a:b.hdf5"),
            "InitialConditions:file_name=/a:b.hdf5");
  EXPECT_THROW(swift::set_from_swift_override("SPH:CFL_condition"), InputError);
  EXPECT_THROW(swift::set_from_swift_override(":key:1"), InputError);
  auto file = ParameterFile::load(swift_data + "sedov.yml", {swift::set_from_swift_override("SPH:CFL_condition:0.2"),
                                                             "InitialConditions:file_name=elsewhere.hdf5"});
  const RunConfig c = read_run_config(file);
  EXPECT_DOUBLE_EQ(c.cfl, 0.2);
  EXPECT_EQ(c.ic_file, swift_data + "elsewhere.hdf5");
}
