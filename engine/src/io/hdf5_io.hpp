#pragma once
// HDF5 initial conditions in SWIFT's layout (docs/physics.md, docs/formats.md), so that SWIFT's ICs
// run here. The snapshot writer, which users of the reader mostly need too, is io/snapshot_writer.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "io/snapshot_writer.hpp"

namespace arena {

struct InitialConditions {
  Box box;
  std::vector<Vec3> x, v;
  std::vector<double> m, h, u;
  std::vector<std::uint64_t> id;
};

// Reads and validates an IC file; a periodic box wraps stray particles, an open box rejects them.
// Throws InputError naming the file and the dataset.
// Every dataset's shape is checked against /PartType0/Coordinates before it is read, and the
// Header's particle counts against the datasets; ParticleIDs must be unique integers.
constexpr std::size_t max_ic_particles = std::size_t{1} << 32;  // SWIFT's NumPart_Total: two 32-bit words
InitialConditions read_initial_conditions(const std::string& path, bool periodic,
                                          std::size_t max_particles = max_ic_particles);
// The same from an HDF5 file already open (a hid_t; `path` names it in messages): the fuzz target's
// entry point, which opens in-memory files.
InitialConditions read_initial_conditions(std::int64_t file_id, const std::string& path, bool periodic,
                                          std::size_t max_particles = max_ic_particles);

}  // namespace arena
