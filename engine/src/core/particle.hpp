#pragma once
// The fields every scheme's particle carries; the engine's loops, time integration, gravity and
// I/O touch only these. Each scheme's particle type derives from PartCore and adds its own fields.
#include <cstdint>

#include "core/vec3.hpp"

namespace arena {

using IntegerTime = std::int64_t;
using TimeBin = std::int8_t;

struct PartCore {
  Vec3 x;        // position
  Vec3 v;        // predicted velocity (drifted; used in the pair loops)
  double m = 0;  // mass
  double h = 0;  // smoothing length (H = gamma_K h is the support)
  double rho = 0;
  double v_sig = 0;  // signal velocity for the time step (the scheme's own definition)
  double dh_dt = 0;
  Vec3 v_full;   // kicked velocity (half-step in the leapfrog)
  Vec3 a_hydro;  // hydrodynamic acceleration from the latest force loop
  Vec3 a_grav;   // gravitational acceleration (zero without gravity)
  double potential = 0;
  std::uint64_t id = 0;
  IntegerTime ti_begin = 0;  // start of the current step on the integer timeline
  TimeBin time_bin = 0;      // step of 2^(bin+1) ticks; 0 only at the initial evaluation
  TimeBin min_ngb_bin = 0;   // limiter (a): smallest active bin among force partners
  TimeBin max_ngb_bin = 0;   // largest bin among force partners: decides whether (b) must look
};

}  // namespace arena
