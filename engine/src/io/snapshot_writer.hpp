#pragma once
// HDF5 snapshots in SWIFT's layout (docs/formats.md), so that they open in swiftsimio and SWIFT
// users' h5py scripts, and run again here as initial conditions.
#include <cstdint>
#include <functional>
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
  UnitSystem units;                               // labels the values (Units group, conversion factors)
  int compression = 0;                            // gzip level of the datasets (Snapshots.compression)
  std::vector<std::uint64_t> ids;
  struct Field {
    std::string name, description;
    UnitExponents units;
    int components;
    std::vector<double> values;  // n x components; or, when empty, made by `fill`
    // Writes the n x components values into its argument: the writer then holds one field's
    // values at a time, not every field's (a snapshot of N particles would otherwise hold about
    // 20 doubles per particle at once, at the peak of the run's memory).
    std::function<void(double*)> fill;
    // The values as the writer reads them: `values`, or `fill` made into `scratch`.
    const double* data(std::size_t n, std::vector<double>& scratch) const {
      if (!fill) return values.data();
      scratch.resize(n * components);
      fill(scratch.data());
      return scratch.data();
    }
  };
  std::vector<Field> fields;
};

// Writes to `path`.tmp and renames, so a reader never sees a half-written snapshot. Attributes
// follow SWIFT's writer (src/common_io.c, src/single_io.c): numbers as arrays of length 1 (or one
// entry per particle type), strings as scalars, the same names and HDF5 types, so that swiftsimio
// and SWIFT users' scripts index them as they index SWIFT's (docs/formats.md).
void write_snapshot(const std::string& path, const SnapshotData& data);

}  // namespace arena
