// The bad-input catalogue (issue 20): every way a user, another code's IC or a typo can hand the
// engine a wrong input. Each case must end with exit code 1, one line on stderr naming the file
// (or the option) and the field, and nothing written: the case's directory is byte-for-byte the
// same before and after the run.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>

#include "cli_helpers.hpp"

using namespace arena;
using namespace arena::test;
namespace fs = std::filesystem;

namespace {

// ---- edits of a valid IC file (as another code might have written it) -----------------------
struct H5File {
  hid_t id;
  explicit H5File(const std::string& path) : id(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {}
  ~H5File() { H5Fclose(id); }
};

// Replaces (or creates) /PartType0/`name` with a dataset of shape `dims` holding 1, 2, 3, ...
// (or `fill` everywhere) of HDF5 type `type`.
void put_dataset(const std::string& path, const std::string& name, std::vector<hsize_t> dims, hid_t type,
                 std::optional<double> fill = std::nullopt) {
  H5File file(path);
  const hid_t group = H5Gopen2(file.id, "PartType0", H5P_DEFAULT);
  if (H5Lexists(group, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(group, name.c_str(), H5P_DEFAULT);
  hsize_t count = 1;
  for (const auto d : dims) count *= d;
  std::vector<double> values(count);
  for (hsize_t k = 0; k < count; ++k) values[k] = fill ? *fill : static_cast<double>(k + 1);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t dataset = H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (count > 0) H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
  H5Dclose(dataset);
  H5Sclose(space);
  H5Gclose(group);
}

void put_string_dataset(const std::string& path, const std::string& name, hsize_t n) {
  H5File file(path);
  const hid_t group = H5Gopen2(file.id, "PartType0", H5P_DEFAULT);
  H5Ldelete(group, name.c_str(), H5P_DEFAULT);
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 8);
  std::vector<char> text(8 * n, 'x');
  const hid_t space = H5Screate_simple(1, &n, nullptr);
  const hid_t dataset = H5Dcreate2(group, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, text.data());
  H5Dclose(dataset);
  H5Sclose(space);
  H5Tclose(type);
  H5Gclose(group);
}

void remove_link(const std::string& path, const std::string& name) {
  H5File file(path);
  H5Ldelete(file.id, name.c_str(), H5P_DEFAULT);
}

// Replaces /Header/`name` with the given values of HDF5 type `type`.
void put_header_attribute(const std::string& path, const std::string& name, const std::vector<double>& values,
                          hid_t type) {
  H5File file(path);
  const hid_t header = H5Gopen2(file.id, "Header", H5P_DEFAULT);
  if (H5Aexists(header, name.c_str()) > 0) H5Adelete(header, name.c_str());
  const hsize_t count = values.size();
  const hid_t space = H5Screate_simple(1, &count, nullptr);
  const hid_t attribute = H5Acreate2(header, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attribute, H5T_NATIVE_DOUBLE, values.data());
  H5Aclose(attribute);
  H5Sclose(space);
  H5Gclose(header);
}

constexpr std::size_t lattice_n = 6 * 6 * 6;  // write_ic's default IC

// ---- the catalogue ------------------------------------------------------------------------
enum class Names { Params, Ic, Option };

struct BadInput {
  std::string name;
  std::string extra_yaml;                             // appended to the valid parameter file
  std::string arguments;                              // after `arena run PARAMS`
  std::function<void(const std::string& dir)> spoil;  // edits DIR/ic.hdf5, DIR/params.yml, ...
  std::string must_mention;                           // or any one of A|B|...
  Names names = Names::Params;
  std::string command = "";  // replaces `run PARAMS ARGUMENTS` when set (DIR substituted)
};

const char* base_params =
    "Scheme: {name: du, kernel: cubic-spline}\n"
    "TimeIntegration: {time_end: 0.001, dt_max: 0.001}\n"
    "InitialConditions: {file_name: ic.hdf5, periodic: true}\n"
    "Snapshots: {basename: snap, output_dir: out}\n";

void overwrite_params(const std::string& dir, const std::string& text) { std::ofstream(dir + "/params.yml") << text; }

std::vector<BadInput> catalogue() {
  const auto ic = [](auto edit) { return [edit](const std::string& dir) { edit(dir + "/ic.hdf5"); }; };
  const auto spoil_field = [](const std::string& name, std::size_t index, double value) {
    return [=](const std::string& dir) {
      write_ic(dir + "/ic.hdf5", [&](SnapshotData& d) { field(d, name)[index] = value; });
    };
  };
  const auto params = [](const std::string& text) {
    return [text](const std::string& dir) { overwrite_params(dir, text); };
  };
  // An IC file kept in engine/fuzz/ (an input that found a bug), as DIR/ic.hdf5.
  const auto copy_ic = [](const std::string& name) {
    return [name](const std::string& dir) {
      fs::copy_file(std::string(ARENA_SOURCE_DIR) + "/engine/fuzz/" + name, dir + "/ic.hdf5",
                    fs::copy_options::overwrite_existing);
    };
  };
  const hid_t f64 = H5T_NATIVE_DOUBLE, u64 = H5T_NATIVE_UINT64;
  const std::size_t n = lattice_n;
  return {
      // The parameter file itself.
      {"ParameterFileMissing", "", "", {}, "not found", Names::Params, "run DIR/nothing.yml"},
      {"ParameterFileEmpty", "", "", params(""), "TimeIntegration.time_end"},
      {"ParameterPathIsADirectory", "", "", {}, "is a directory", Names::Params, "run DIR"},
      {"BrokenYaml", "SPH: {resolution_eta: [1.2\n", "", {}, "broken YAML"},
      {"TopLevelIsAList", "", "", params("- 1\n- 2\n"), "top level"},
      {"SectionIsAScalar", "SPH: 3\n", "", {}, "section 'SPH'"},
      {"KeyIsNotAName", "SPH: {[1, 2]: 3}\n", "", {}, "plain names"},
      {"UnknownKeySuggestsTheNearest", "SPH: {CFL_conditon: 0.1}\n", "", {}, "did you mean SPH.CFL_condition?"},
      {"UnknownSectionSuggestsTheNearest", "SPHH: {CFL_condition: 0.1}\n", "", {}, "did you mean SPH.CFL_condition?"},
      {"DuplicateKey",
       "SPH:\n  CFL_condition: 0.2\n  CFL_condition: 0.3\n",
       "",
       {},
       "SPH.CFL_condition is given twice"},
      {"DuplicateSection", "SPH: {CFL_condition: 0.2}\nSPH: {h_max: 1}\n", "", {}, "SPH is given twice"},
      {"WrongType", "SPH: {CFL_condition: fast}\n", "", {}, "SPH.CFL_condition"},
      {"WrongTypeList", "", "--set 'Snapshots.output_list={a: 1}'", {}, "Snapshots.output_list"},
      {"MissingRequiredTimeEnd", "", "", params("InitialConditions: {file_name: ic.hdf5}\n"),
       "TimeIntegration.time_end"},
      {"MissingRequiredIcFileName", "", "", params("TimeIntegration: {time_end: 0.001}\n"),
       "InitialConditions.file_name"},
      {"TimeEndInfinite", "", "--set TimeIntegration.time_end=.inf", {}, "TimeIntegration.time_end"},
      {"TimeEndNan", "", "--set TimeIntegration.time_end=.nan", {}, "TimeIntegration.time_end"},
      {"TimeEndBeforeBegin", "", "--set TimeIntegration.time_end=-1", {}, "TimeIntegration.time_end"},
      {"DtMinAboveDtMax", "", "--set TimeIntegration.dt_min=0.1", {}, "TimeIntegration.dt_min"},
      {"CflZero", "", "--set SPH.CFL_condition=0", {}, "SPH.CFL_condition"},
      {"CflAboveOne", "", "--set SPH.CFL_condition=1.5", {}, "SPH.CFL_condition"},
      {"EtaNegative", "", "--set SPH.resolution_eta=-1", {}, "SPH.resolution_eta"},
      {"HMinAboveHMax", "", "--set SPH.h_min=0.5 --set SPH.h_max=0.1", {}, "SPH.h_min"},
      {"GhostIterationsHuge", "", "--set SPH.max_ghost_iterations=10000000000", {}, "SPH.max_ghost_iterations"},
      {"ListScaleTooSmall", "", "--set Neighbours.list_scale=1.0", {}, "Neighbours.list_scale"},
      {"StatisticsDeltaNegative", "", "--set Statistics.delta_time=-1", {}, "Statistics.delta_time"},
      {"SnapshotsDeltaNegative", "", "--set Snapshots.delta_time=-1", {}, "Snapshots.delta_time"},
      {"OutputListOutsideTheRun", "", "--set 'Snapshots.output_list=[5.0]'", {}, "Snapshots.output_list"},
      {"OutputListNan", "", "--set 'Snapshots.output_list=[.nan]'", {}, "Snapshots.output_list"},
      {"BasenameEscapes", "", "--set Snapshots.basename=../escape", {}, "Snapshots.basename"},
      {"BasenameIsAPath", "", "--set Snapshots.basename=sub/snap", {}, "Snapshots.basename"},
      {"BasenameEmpty", "", "--set 'Snapshots.basename=\"\"'", {}, "Snapshots.basename"},
      {"OutputDirCannotBeCreated", "", "--set Snapshots.output_dir=/proc/arena-x", {}, "Snapshots.output_dir"},
      {"OutputDirIsAFile", "", "--set Snapshots.output_dir=ic.hdf5", {}, "Snapshots.output_dir"},
      {"OutputDirHoldsAnEarlierRun", "", "",
       [](const std::string& dir) {
         fs::create_directories(dir + "/out");
         std::ofstream(dir + "/out/snap_0007.hdf5") << "an earlier run's snapshot";
       },
       "--overwrite"},
      {"RestartsDirectoryUnderAFile", "", "--set Restarts.directory=ic.hdf5/restart", {}, "Restarts.directory"},
      {"SetWithoutEquals", "", "--set SPH.CFL_condition", {}, "--set"},
      {"UnknownScheme", "", "--set Scheme.name=magic", {}, "Scheme.name"},
      {"UnknownKernel", "", "--set Scheme.kernel=gaussian", {}, "Scheme.kernel"},
      {"GravitySofteningZero", "", "--set Gravity.enabled=true --set Gravity.softening=0", {}, "Gravity.softening"},
      // The initial conditions.
      {"IcMissing", "", "", [](const std::string& dir) { fs::remove(dir + "/ic.hdf5"); }, "not found", Names::Ic},
      {"IcEmptyFile", "", "", [](const std::string& dir) { std::ofstream(dir + "/ic.hdf5", std::ios::trunc); },
       "not an HDF5 file", Names::Ic},
      {"IcIsText", "", "", [](const std::string& dir) { std::ofstream(dir + "/ic.hdf5") << "x y z\n1 2 3\n"; },
       "not an HDF5 file", Names::Ic},
      {"IcIsADirectory", "", "",
       [](const std::string& dir) {
         fs::remove(dir + "/ic.hdf5");
         fs::create_directories(dir + "/ic.hdf5");
       },
       "directory", Names::Ic},
      {"HeaderMissing", "", "", ic([](const std::string& p) { remove_link(p, "Header"); }), "/Header", Names::Ic},
      {"BoxSizeMissing", "", "", ic([](const std::string& p) {
         H5File file(p);
         H5Adelete_by_name(file.id, "Header", "BoxSize", H5P_DEFAULT);
       }),
       "BoxSize", Names::Ic},
      {"BoxSizeZero", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "BoxSize", {0, 1, 1}, f64);
       }),
       "BoxSize", Names::Ic},
      {"BoxSizeNegative", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "BoxSize", {1, -1, 1}, f64);
       }),
       "BoxSize", Names::Ic},
      {"BoxSizeInfinite", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "BoxSize", {1, INFINITY, 1}, f64);
       }),
       "BoxSize", Names::Ic},
      {"BoxSizeTwoValues", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "BoxSize", {1, 1}, f64);
       }),
       "BoxSize", Names::Ic},
      {"NumPartTotalDisagrees", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "NumPart_Total", {100, 0, 0, 0, 0, 0}, H5T_NATIVE_UINT);
       }),
       "NumPart_Total", Names::Ic},
      {"NumPartThisFileDisagrees", "", "", ic([=](const std::string& p) {
         put_header_attribute(p, "NumPart_ThisFile", {300, 0, 0, 0, 0, 0}, H5T_NATIVE_UINT);
       }),
       "NumPart_ThisFile", Names::Ic},
      {"MultiFileIc", "", "",
       ic([=](const std::string& p) { put_header_attribute(p, "NumFilesPerSnapshot", {4}, H5T_NATIVE_INT); }),
       "NumFilesPerSnapshot", Names::Ic},
      {"PartType0Missing", "", "", ic([](const std::string& p) { remove_link(p, "PartType0"); }), "/PartType0",
       Names::Ic},
      {"CoordinatesMissing", "", "", ic([](const std::string& p) { remove_link(p, "PartType0/Coordinates"); }),
       "Coordinates", Names::Ic},
      {"CoordinatesTwoColumns", "", "", ic([=](const std::string& p) {
         put_dataset(p, "Coordinates", {n, 2}, f64, 0.5);
       }),
       "Coordinates", Names::Ic},
      {"CoordinatesRankThree", "", "", ic([=](const std::string& p) {
         put_dataset(p, "Coordinates", {n, 3, 2}, f64, 0.5);
       }),
       "Coordinates", Names::Ic},
      {"CoordinatesEmpty", "", "", ic([=](const std::string& p) {
         put_dataset(p, "Coordinates", {0, 3}, f64);
       }),
       "no particles", Names::Ic},
      {"MassesMissing", "", "", ic([](const std::string& p) { remove_link(p, "PartType0/Masses"); }), "Masses",
       Names::Ic},
      {"MassesMoreRows", "", "", ic([=](const std::string& p) { put_dataset(p, "Masses", {n + 5}, f64, 1e-3); }),
       "Masses", Names::Ic},
      {"MassesAreText", "", "", ic([=](const std::string& p) { put_string_dataset(p, "Masses", n); }), "Masses",
       Names::Ic},
      {"ParticleIDsMoreRows", "", "", ic([=](const std::string& p) { put_dataset(p, "ParticleIDs", {n + 84}, u64); }),
       "ParticleIDs", Names::Ic},
      {"ParticleIDsFewerRows", "", "", ic([=](const std::string& p) { put_dataset(p, "ParticleIDs", {10}, u64); }),
       "ParticleIDs", Names::Ic},
      {"ParticleIDsTwoColumns", "", "", ic([=](const std::string& p) {
         put_dataset(p, "ParticleIDs", {n, 2}, u64);
       }),
       "ParticleIDs", Names::Ic},
      {"ParticleIDsRepeated", "", "", ic([=](const std::string& p) { put_dataset(p, "ParticleIDs", {n}, u64, 7.0); }),
       "ID 7 more than once", Names::Ic},
      {"ParticleIDsAreFloats", "", "", ic([=](const std::string& p) { put_dataset(p, "ParticleIDs", {n}, f64); }),
       "ParticleIDs", Names::Ic},
      {"VelocityNan", "", "", spoil_field("Velocities", 4, std::nan("")), "Velocities", Names::Ic},
      {"CoordinateInfinite", "", "", spoil_field("Coordinates", 9, INFINITY), "Coordinates", Names::Ic},
      {"MassZero", "", "", spoil_field("Masses", 3, 0.0), "Masses", Names::Ic},
      {"InternalEnergyNegative", "", "", spoil_field("InternalEnergy", 7, -1.0), "InternalEnergy", Names::Ic},
      {"SmoothingLengthZero", "", "", spoil_field("SmoothingLength", 2, 0.0), "SmoothingLength", Names::Ic},
      {"SmoothingLengthAboveHalfTheBox", "", "", spoil_field("SmoothingLength", 2, 0.4), "SmoothingLength", Names::Ic},
      {"ParticleOutsideAnOpenBox", "", "--set InitialConditions.periodic=false", spoil_field("Coordinates", 0, 1.5),
       "outside the open box", Names::Ic},
      // Files that crash Debian's libhdf5 1.10.8 itself (found by fuzz_ic_bytes): the IC is read in
      // a child process (io/child_read.hpp), whose death is reported as bad input. The release
      // build reads five of them to an ordinary error (HDF5 overruns a buffer silently); the
      // sanitized build (abort_on_error=1) sees the overrun and the child aborts (signal 6).
      {"IcCrashesLibhdf5NullMemcpy", "", "", copy_ic("libhdf5_crashes/null_memcpy_in_H5F__accum_read.hdf5"),
       "the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      {"IcCrashesLibhdf5NullMemcpyContiguousRead", "", "", copy_ic("libhdf5_crashes/null_memcpy_in_H5VM_memcpyvv.hdf5"),
       "/Header|the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      {"IcCrashesLibhdf5StackSmash", "", "", copy_ic("libhdf5_crashes/stack_smash_in_H5T__bit_get_d.hdf5"),
       "/Header|the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      {"IcCrashesLibhdf5StrdupOverflow", "", "", copy_ic("corpus/fuzz_ic_bytes/libhdf5_strdup_overflow.hdf5"),
       "/Header|the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      {"IcCrashesLibhdf5HugeLocalHeap", "", "", copy_ic("corpus/fuzz_ic_bytes/libhdf5_huge_local_heap.hdf5"),
       "/Header|the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      {"IcCrashesLibhdf5HugeMalloc", "", "", copy_ic("corpus/fuzz_ic_bytes/libhdf5_huge_malloc.hdf5"),
       "/Header|the HDF5 library failed reading this file (corrupt structure; signal ", Names::Ic},
      // The command line.
      {"ThreadsHuge", "", "--threads 100000", {}, "--threads", Names::Option},
      {"ThreadsZero", "", "--threads 0", {}, "--threads", Names::Option},
      {"ThreadsNegative", "", "--threads -1", {}, "--threads", Names::Option},
      {"ThreadsNotANumber", "", "--threads many", {}, "--threads", Names::Option},
      {"RestartDirMissing", "", "--restart DIR/nodir", {}, "--restart", Names::Option},
      {"RestartDirWithoutRestartFile", "", "--restart DIR", {}, "no complete restart file", Names::Option},
      {"UnknownOption", "", "--frobnicate", {}, "--frobnicate", Names::Option},
      {"NoSubcommand", "", "", {}, "subcommand", Names::Option, ""},
  };
}

// Every file below `dir` with its size and bytes: "nothing written" means this does not change.
std::map<std::string, std::string> tree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    files[entry.path().string()] = entry.is_regular_file() ? read_text(entry.path().string()) : "<dir>";
  return files;
}

std::string substitute(std::string text, const std::string& dir) {
  for (std::size_t pos = 0; (pos = text.find("DIR", pos)) != std::string::npos; pos += dir.size())
    text.replace(pos, 3, dir);
  return text;
}

class BadInputCatalogue : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputCatalogue, ExitsOneWithOneLineNamingFileAndFieldAndWritesNothing) {
  const BadInput& c = GetParam();
  const auto dir = temporary_directory("bad-" + c.name);
  write_ic(dir + "/ic.hdf5");
  overwrite_params(dir, base_params + c.extra_yaml);
  if (c.spoil) c.spoil(dir);
  const auto before = tree(dir);
  const std::string arguments = c.command.empty() && c.name != "NoSubcommand"
                                    ? "run " + dir + "/params.yml " + substitute(c.arguments, dir)
                                    : substitute(c.command, dir);
  const auto outcome = run_arena(arguments);
  EXPECT_EQ(outcome.exit_code, 1) << outcome.stderr_text;
  EXPECT_EQ(count_lines(outcome.stderr_text), 1) << outcome.stderr_text;
  bool mentioned = false;
  for (std::size_t from = 0, bar = 0; bar != std::string::npos; from = bar + 1) {
    bar = c.must_mention.find('|', from);
    mentioned |= outcome.stderr_text.find(c.must_mention.substr(from, bar - from)) != std::string::npos;
  }
  EXPECT_TRUE(mentioned) << "does not mention " << c.must_mention << ": " << outcome.stderr_text;
  if (c.names == Names::Params) {
    const std::string named = c.command.empty() ? dir + "/params.yml" : dir;
    EXPECT_NE(outcome.stderr_text.find(named), std::string::npos) << outcome.stderr_text;
  } else if (c.names == Names::Ic) {
    EXPECT_NE(outcome.stderr_text.find(dir + "/ic.hdf5"), std::string::npos) << outcome.stderr_text;
  }
  EXPECT_TRUE(tree(dir) == before) << "files written or changed despite bad input";
  EXPECT_FALSE(fs::exists(dir + "/../escape_0000.hdf5"));
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInputCatalogue, ::testing::ValuesIn(catalogue()),
                         [](const auto& info) { return info.param.name; });

TEST(BadInputCatalogue, HasAtLeastFortyCases) { EXPECT_GE(catalogue().size(), 40u); }

}  // namespace
