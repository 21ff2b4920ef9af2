#pragma once
// The engine's resolved run-time settings, read once from the parameter file. docs/parameters.md
// documents every key; scheme-specific keys are read by the scheme itself.
#include <limits>
#include <string>
#include <vector>

#include "core/parameters.hpp"
#include "core/unit_system.hpp"
#include "hydro/h_solver.hpp"

namespace arena {

struct RunConfig {
  std::string parameter_file;
  std::string scheme = "pu";
  std::string kernel = "wendland-c2";

  double cfl = 0.1;
  HSolverParams h_solver;
  double max_volume_change = 1.4;

  double time_begin = 0, time_end = 1;
  double dt_min = 1e-10, dt_max = 1e-2;
  bool timestep_limiter = true;
  // TimeIntegration.limiter_rule: "bins" (SWIFT@HEAD: neighbours within 2 bins) or "vsig_ratio"
  // (SWIFT@2019, which the paper ran: wake a neighbour whose v_sig is 4.1 times smaller onto the
  // smallest bin starting now; no prevention). docs/physics.md 3.5.
  bool limiter_vsig_ratio = false;
  bool global_timestep = false;  // every particle on the smallest step (for tests and comparisons)
  bool lazy_drift = true;        // drift only the leaves a step reaches (docs/physics.md 3.7)

  std::string ic_file;
  bool periodic = true;
  double smoothing_length_scaling = 1.0;
  // Neighbours.list_scale: Verlet lists reach this times H at their build (0: the engine's
  // choice per scheme family). Only speed depends on it; results are identical.
  double list_scale = 0;

  std::string snapshot_basename = "snapshot";
  std::string output_dir = ".";
  std::vector<double> output_list;
  double output_delta_time = 0;  // > 0: also a snapshot every interval from time_begin
  int snapshot_compression = 0;  // gzip level 0-9 of the snapshot datasets
  UnitSystem units;              // InternalUnitSystem: labels the snapshots' values in cgs

  double statistics_delta_time = 0;  // 0: first and last step only

  double damping_time = 0;         // Relaxation: v *= exp(-dt / damping_time) each kick (glass making)
  double quench_damping_time = 0;  // Relaxation: damping time from quench_start_time on (0: none)
  double quench_start_time = 0;

  bool gravity = false;
  double gravity_G = 1.0;
  double gravity_softening = 0.001;
  double gravity_theta = 0.4;
  double gravity_eta = 0.025;
  double gravity_relative_tolerance = 0.003;  // relative opening criterion (0: geometric only)
  double gravity_max_opening_angle = 0.7;

  // Health: relative drifts of total energy, mass and momentum that fail the run (0: off). With
  // any bound set, the totals are taken every step (an O(N) sum), else only at statistics rows.
  double max_energy_drift = 0;
  double max_mass_drift = 0;
  double max_momentum_drift = 0;           // |P - P0| over sum m|v|
  double max_h_at_bounds_fraction = 0.01;  // Health: share of particles allowed at h_max
  double max_vacuum_fraction = 0.01;       // Health: share allowed in GIZMO's rescued vacuum state

  bool restarts = true;                      // Restarts.enabled
  double restart_delta_wall_seconds = 1800;  // Restarts.delta_wall_seconds (0: after every step)
  std::string restart_dir;                   // Restarts.directory (default output_dir/restart)
  bool restart_keep = false;                 // Restarts.keep_at_end: keep the files of a finished run
  std::string resume_from;                   // arena run --restart DIR
  std::vector<std::string> overrides;        // the --set overrides (stored in restart files)

  bool overwrite = false;  // arena run --overwrite: replace an earlier run's outputs
  int threads = 0;         // 0: OpenMP default
  bool quiet = false;
};

// Reads every engine key (not the scheme's) and resolves paths against the file's directory.
RunConfig read_run_config(ParameterFile& file);

}  // namespace arena
