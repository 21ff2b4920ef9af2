#pragma once
// What read_initial_conditions promises about what it returns (io/hdf5_io.hpp): a fuzz target
// that gets an IC back checks it, so that an input the reader should have rejected is a finding
// too, not only a crash.
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "io/hdf5_io.hpp"

namespace arena::fuzz {

inline void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "read_initial_conditions returned an IC that breaks its promise: %s\n", what);
  std::abort();
}

inline void check_invariants(const InitialConditions& ic) {
  const std::size_t n = ic.x.size();
  require(n > 0, "no particles");
  require(ic.v.size() == n && ic.m.size() == n && ic.h.size() == n && ic.u.size() == n && ic.id.size() == n,
          "fields of different lengths");
  for (int a = 0; a < 3; ++a) require(ic.box.size[a] > 0 && std::isfinite(ic.box.size[a]), "box size");
  for (std::size_t i = 0; i < n; ++i) {
    require(ic.box.inside(ic.x[i]), "a particle outside the box");
    for (int a = 0; a < 3; ++a) require(std::isfinite(ic.v[i][a]), "a velocity not finite");
    require(ic.m[i] > 0 && std::isfinite(ic.m[i]), "a mass not positive and finite");
    require(ic.h[i] > 0 && std::isfinite(ic.h[i]), "a smoothing length not positive and finite");
    require(ic.u[i] > 0 && std::isfinite(ic.u[i]), "an internal energy not positive and finite");
  }
  auto ids = ic.id;
  std::sort(ids.begin(), ids.end());
  require(std::adjacent_find(ids.begin(), ids.end()) == ids.end(), "repeated particle IDs");
}

// The reader closes every dataset, group, attribute, dataspace and type it opened (RAII Handle):
// only the file itself is left open, by the caller.
inline void require_all_closed(std::int64_t file) {
  require(H5Fget_obj_count(file, H5F_OBJ_ALL | H5F_OBJ_LOCAL) == 1, "HDF5 objects left open by the reader");
}

}  // namespace arena::fuzz
