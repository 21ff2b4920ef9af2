#pragma once
// HDF5 snapshots in SWIFT's layout (docs/formats.md), so that they open in swiftsimio and SWIFT
// users' h5py scripts, and run again here as initial conditions.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "io/output_field.hpp"

namespace arena {

struct SnapshotData {
  double time = 0;
  Box box;
  std::string scheme, scheme_description, kernel, git_commit;
  double eta = 0, kernel_gamma = 0, neighbours = 0, cfl = 0;
  std::map<std::string, std::string> parameters;  // "Section.key" -> resolved value
  std::vector<std::uint64_t> ids;
  struct Field {
    std::string name, description;
    UnitExponents units;
    int components;
    std::vector<double> values;  // n x components
  };
  std::vector<Field> fields;
};

// Writes to `path`.tmp and renames, so a reader never sees a half-written snapshot.
void write_snapshot(const std::string& path, const SnapshotData& data);

}  // namespace arena
