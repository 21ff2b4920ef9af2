#pragma once
// What a snapshot holds: the header (scheme, kernel, resolution, parameters) and the core fields
// every scheme writes under their SWIFT names, then the scheme's own (S::output_fields()), then
// gravity's when it runs. LastGood (diagnostics/last_good.hpp) keeps rows of the same fields.
#include <map>
#include <string>
#include <vector>

#include "core/version.hpp"
#include "hydro/scheme_concept.hpp"
#include "io/hdf5_io.hpp"
#include "io/output_field.hpp"
#include "kernels/kernels.hpp"
#include "sim/run_config.hpp"

namespace arena {

// The per-particle fields of a snapshot, in the order it writes them.
template <Scheme S>
std::vector<OutputField<typename S::Part>> snapshot_fields(bool with_gravity) {
  using Part = typename S::Part;
  std::vector<OutputField<Part>> fields;
  auto add = [&](OutputField<Part> field) { fields.push_back(std::move(field)); };
  add({"Coordinates", "Co-moving positions of the particles", units::length, 3,
       [](const Part& p, double* o) { o[0] = p.x.x, o[1] = p.x.y, o[2] = p.x.z; }});
  add({"Velocities", "Peculiar velocities of the particles", units::velocity, 3,
       [](const Part& p, double* o) { o[0] = p.v.x, o[1] = p.v.y, o[2] = p.v.z; }});
  add({"Masses", "Masses of the particles", units::mass, 1, [](const Part& p, double* o) { o[0] = p.m; }});
  add({"SmoothingLengths", "Co-moving smoothing lengths (FWHM of the kernel) of the particles", units::length, 1,
       [](const Part& p, double* o) { o[0] = p.h; }});
  add({"InternalEnergies", "Co-moving thermal energies per unit mass of the particles", units::specific_energy, 1,
       [](const Part& p, double* o) { o[0] = S::internal_energy(p); }});
  add({"Densities", "Co-moving mass densities of the particles", units::density, 1,
       [](const Part& p, double* o) { o[0] = p.rho; }});
  add({"Pressures", "Co-moving pressures of the particles", units::pressure, 1,
       [](const Part& p, double* o) { o[0] = S::pressure(p); }});
  add({"TimeBins", "Time bins of the particles", units::none, 1, [](const Part& p, double* o) { o[0] = p.time_bin; }});
  for (auto& field : S::output_fields()) add(std::move(field));
  if (with_gravity) {
    add({"Potentials", "Gravitational potentials of the particles", {0, 2, -2}, 1, [](const Part& p, double* o) {
           o[0] = p.potential;
         }});
    add({"GravityAccelerations", "Gravitational accelerations of the particles", units::acceleration, 3,
         [](const Part& p, double* o) { o[0] = p.a_grav.x, o[1] = p.a_grav.y, o[2] = p.a_grav.z; }});
  }
  return fields;
}

// The fields a step does not change once its active particles are drifted (the step's first
// stage): the positions, which only a drift changes. LastGood keeps no rows of them.
inline std::vector<std::string> fields_fixed_in_step() { return {"Coordinates"}; }

template <Scheme S, kernels::Kernel K>
SnapshotData snapshot_data(const std::vector<typename S::Part>& parts, double t, const Box& box,
                           const RunConfig& config, const std::map<std::string, std::string>& parameters,
                           bool with_gravity) {
  SnapshotData data;
  data.time = t;
  data.box = box;
  data.scheme = std::string(S::name);
  data.scheme_description = std::string(S::description);
  data.kernel = std::string(K::name);
  data.git_commit = git_commit();
  data.eta = config.h_solver.eta;
  data.kernel_gamma = K::gamma;
  data.neighbours = kernels::neighbour_number<K>(config.h_solver.eta);
  data.cfl = config.cfl;
  data.parameters = parameters;
  data.units = config.units;
  data.compression = config.snapshot_compression;
  const std::size_t n = parts.size();
  data.ids.resize(n);
  for (std::size_t i = 0; i < n; ++i) data.ids[i] = parts[i].id;
  for (auto& field : snapshot_fields<S>(with_gravity)) {  // made as the writer reaches it (the particles outlive it)
    SnapshotData::Field out{field.name, field.description, field.units, field.components, {}, {}};
    out.fill = [&parts, get = std::move(field.get), c = field.components](double* values) {
      for (std::size_t i = 0; i < parts.size(); ++i) get(parts[i], values + i * c);
    };
    data.fields.push_back(std::move(out));
  }
  return data;
}

}  // namespace arena
