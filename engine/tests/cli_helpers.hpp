#pragma once
// Helpers for tests that run the arena binary: IC files, the binary's outcome, snapshot contents.
#include <hdf5.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "io/hdf5_io.hpp"
#include "sim_helpers.hpp"

namespace arena::test {

struct Outcome {
  int exit_code;
  std::string stderr_text;
};

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// `arena ARGUMENTS` (runs get --quiet), its exit code and stderr.
inline Outcome run_arena(const std::string& arguments) {
  const std::string err = temporary_directory("cli-stderr") + "/stderr.txt";
  const bool is_run = arguments.rfind("run ", 0) == 0;
  const std::string command =
      std::string(ARENA_BINARY) + " " + arguments + (is_run ? " --quiet" : "") + " > /dev/null 2> " + err;
  const int status = std::system(command.c_str());
  return {WEXITSTATUS(status), read_text(err)};
}

inline int count_lines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// An IC file in SWIFT's snapshot layout (default: a 6^3 lattice), with a hook to spoil a field.
inline void write_ic(const std::string& path, const std::function<void(SnapshotData&)>& spoil = {},
                     const InitialConditions& ic = lattice(6)) {
  SnapshotData data;
  data.box = ic.box;
  data.ids = ic.id;
  auto scalar = [&](const std::string& name, const std::vector<double>& values) {
    data.fields.push_back({name, "", {}, 1, values, {}});
  };
  auto vector = [&](const std::string& name, const std::vector<Vec3>& values) {
    SnapshotData::Field field{name, "", {}, 3, {}, {}};
    for (const auto& v : values) field.values.insert(field.values.end(), {v.x, v.y, v.z});
    data.fields.push_back(field);
  };
  vector("Coordinates", ic.x);
  vector("Velocities", ic.v);
  scalar("Masses", ic.m);
  scalar("SmoothingLength", ic.h);
  scalar("InternalEnergy", ic.u);
  if (spoil) spoil(data);
  write_snapshot(path, data);
}

inline std::vector<double>& field(SnapshotData& data, const std::string& name) {
  for (auto& f : data.fields)
    if (f.name == name) return f.values;
  throw std::runtime_error("no field " + name);
}

// Raw bytes of every dataset of /PartType0 by name, and the snapshot time: what "the same
// snapshot, bit for bit" compares (the Parameters group names the output directory).
struct SnapshotBytes {
  double time = -1;
  std::map<std::string, std::string> datasets;
  bool operator==(const SnapshotBytes&) const = default;
};

inline SnapshotBytes snapshot_bytes(const std::string& path) {
  SnapshotBytes out;
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file < 0) return out;
  const hid_t header = H5Gopen2(file, "Header", H5P_DEFAULT);
  const hid_t time = H5Aopen(header, "Time", H5P_DEFAULT);
  H5Aread(time, H5T_NATIVE_DOUBLE, &out.time);
  H5Aclose(time);
  H5Gclose(header);
  const hid_t group = H5Gopen2(file, "PartType0", H5P_DEFAULT);
  H5G_info_t info;
  H5Gget_info(group, &info);
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    char name[256];
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name, sizeof name, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(group, name, H5P_DEFAULT);
    const hid_t type = H5Dget_type(dataset);
    std::string bytes(H5Dget_storage_size(dataset), '\0');
    H5Dread(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    out.datasets[name] = std::move(bytes);
    H5Tclose(type);
    H5Dclose(dataset);
  }
  H5Gclose(group);
  H5Fclose(file);
  return out;
}

}  // namespace arena::test
