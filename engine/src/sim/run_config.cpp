#include "sim/run_config.hpp"

#include <algorithm>

#include "core/errors.hpp"
#include "core/swift_parameters.hpp"

namespace arena {

RunConfig read_run_config(ParameterFile& file) {
  RunConfig c;
  c.parameter_file = file.path();
  c.scheme = file.get_string("Scheme.name", c.scheme);
  c.kernel = file.get_string("Scheme.kernel", c.kernel);

  c.h_solver.eta = file.get_double("SPH.resolution_eta", 1.2348);
  c.cfl = file.get_double("SPH.CFL_condition", c.cfl);
  c.h_solver.tolerance = file.get_double("SPH.h_tolerance", 1e-4);
  c.h_solver.h_max = file.get_double("SPH.h_max", std::numeric_limits<double>::infinity());
  c.h_solver.h_min = file.get_double("SPH.h_min", 0.0);
  const long max_iterations = file.get_int("SPH.max_ghost_iterations", 30);
  c.h_solver.max_iterations = static_cast<int>(std::clamp(max_iterations, 0L, 1000000L));
  c.max_volume_change = file.get_double("SPH.max_volume_change", c.max_volume_change);

  c.time_begin = file.get_double("TimeIntegration.time_begin", 0.0);
  c.time_end = file.require_double("TimeIntegration.time_end");
  c.dt_min = file.get_double("TimeIntegration.dt_min", c.dt_min);
  c.dt_max = file.get_double("TimeIntegration.dt_max", c.dt_max);
  c.timestep_limiter = file.get_bool("TimeIntegration.timestep_limiter", true);
  const std::string limiter_rule = file.get_string("TimeIntegration.limiter_rule", "bins");
  if (limiter_rule != "bins" && limiter_rule != "vsig_ratio")
    throw InputError(file.path() + ": TimeIntegration.limiter_rule must be bins or vsig_ratio, not '" + limiter_rule +
                     "'");
  c.limiter_vsig_ratio = limiter_rule == "vsig_ratio";
  c.global_timestep = file.get_bool("TimeIntegration.global_timestep", false);
  c.lazy_drift = file.get_bool("TimeIntegration.lazy_drift", true);

  c.ic_file = file.resolve_path(file.require_string("InitialConditions.file_name"));
  c.periodic = file.get_bool("InitialConditions.periodic", true);
  c.smoothing_length_scaling = file.get_double("InitialConditions.smoothing_length_scaling", 1.0);
  c.list_scale = file.get_double("Neighbours.list_scale", 0.0);

  c.snapshot_basename = file.get_string("Snapshots.basename", c.snapshot_basename);
  c.output_dir = file.resolve_path(file.get_string("Snapshots.output_dir", "."));
  c.output_list = file.get_double_list("Snapshots.output_list", {});
  c.output_delta_time = file.get_double("Snapshots.delta_time", 0.0);
  c.snapshot_compression = static_cast<int>(file.get_int("Snapshots.compression", 0));
  c.units = read_unit_system(file);
  c.statistics_delta_time = file.get_double("Statistics.delta_time", 0.0);
  c.damping_time = file.get_double("Relaxation.damping_time", 0.0);
  c.quench_damping_time = file.get_double("Relaxation.quench_damping_time", 0.0);
  c.quench_start_time = file.get_double("Relaxation.quench_start_time", c.time_end);

  c.gravity = file.get_bool("Gravity.enabled", false);
  c.gravity_G = file.get_double("Gravity.G", c.gravity_G);
  c.gravity_softening = file.get_double("Gravity.softening", c.gravity_softening);
  c.gravity_theta = file.get_double("Gravity.opening_angle", c.gravity_theta);
  c.gravity_eta = file.get_double("Gravity.eta", c.gravity_eta);
  c.gravity_relative_tolerance = file.get_double("Gravity.relative_opening_tolerance", c.gravity_relative_tolerance);
  c.gravity_max_opening_angle = file.get_double("Gravity.max_opening_angle", c.gravity_max_opening_angle);
  c.max_energy_drift = file.get_double("Health.max_energy_drift", 0.0);
  c.max_mass_drift = file.get_double("Health.max_mass_drift", 0.0);
  c.max_momentum_drift = file.get_double("Health.max_momentum_drift", 0.0);
  c.max_h_at_bounds_fraction = file.get_double("Health.max_h_at_bounds_fraction", c.max_h_at_bounds_fraction);
  c.max_vacuum_fraction = file.get_double("Health.max_vacuum_fraction", c.max_vacuum_fraction);
  c.restarts = file.get_bool("Restarts.enabled", c.restarts);
  c.restart_delta_wall_seconds = file.get_double("Restarts.delta_wall_seconds", c.restart_delta_wall_seconds);
  const auto restart_dir = file.get_string("Restarts.directory", "");  // "": output_dir/restart
  c.restart_dir = restart_dir.empty() ? c.output_dir + "/restart" : file.resolve_path(restart_dir);
  c.restart_keep = file.get_bool("Restarts.keep_at_end", c.restart_keep);

  const auto& path = file.path();
  auto check = [&](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw InputError(path + ": " + key + " " + what);
  };
  check(c.h_solver.eta > 0, "SPH.resolution_eta", "must be positive");
  check(c.cfl > 0 && c.cfl <= 1, "SPH.CFL_condition", "must be in (0, 1]");
  check(c.h_solver.tolerance > 0 && c.h_solver.tolerance < 1, "SPH.h_tolerance", "must be in (0, 1)");
  check(c.h_solver.h_max > 0, "SPH.h_max", "must be positive");
  check(c.h_solver.h_min >= 0 && c.h_solver.h_min < c.h_solver.h_max, "SPH.h_min",
        "must be at least 0 and below SPH.h_max");
  check(c.max_volume_change > 1, "SPH.max_volume_change", "must be above 1");
  check(max_iterations > 0 && max_iterations <= 1000000, "SPH.max_ghost_iterations", "must be in [1, 10^6]");
  check(c.time_end > c.time_begin, "TimeIntegration.time_end", "must be after time_begin");
  check(c.dt_min > 0 && c.dt_min <= c.dt_max, "TimeIntegration.dt_min", "must be positive and at most dt_max");
  check(c.list_scale == 0 || (c.list_scale > 1.15 && c.list_scale <= 3), "Neighbours.list_scale",
        "must be 0 (automatic) or in (1.15, 3]: the density gather reaches 1.15 H");
  check(c.smoothing_length_scaling > 0, "InitialConditions.smoothing_length_scaling", "must be positive");
  check(c.output_delta_time >= 0, "Snapshots.delta_time", "must not be negative");
  check(c.statistics_delta_time >= 0, "Statistics.delta_time", "must not be negative");
  // The basename is a file name in output_dir, never a path out of it.
  check(!c.snapshot_basename.empty() && c.snapshot_basename.find_first_of("/\\") == std::string::npos &&
            c.snapshot_basename != "." && c.snapshot_basename != "..",
        "Snapshots.basename",
        "must be a file name without '/' (snapshots go into Snapshots.output_dir), got '" + c.snapshot_basename + "'");
  check(!c.output_dir.empty(), "Snapshots.output_dir", "must not be empty");
  check(c.snapshot_compression >= 0 && c.snapshot_compression <= 9, "Snapshots.compression", "must be 0 to 9");
  check(c.damping_time >= 0, "Relaxation.damping_time", "must not be negative");
  check(c.quench_damping_time >= 0, "Relaxation.quench_damping_time", "must not be negative");
  check(!c.gravity || c.gravity_softening > 0, "Gravity.softening", "must be positive");
  check(!c.gravity || (c.gravity_theta > 0 && c.gravity_theta < 1.5), "Gravity.opening_angle", "must be in (0, 1.5)");
  check(!c.gravity || c.gravity_G > 0, "Gravity.G", "must be positive");
  check(!c.gravity || c.gravity_eta > 0, "Gravity.eta", "must be positive");
  check(c.restart_delta_wall_seconds >= 0, "Restarts.delta_wall_seconds", "must not be negative");
  check(c.max_energy_drift >= 0, "Health.max_energy_drift", "must not be negative");
  check(c.max_mass_drift >= 0, "Health.max_mass_drift", "must not be negative");
  check(c.max_momentum_drift >= 0, "Health.max_momentum_drift", "must not be negative");
  check(c.gravity_relative_tolerance >= 0, "Gravity.relative_opening_tolerance", "must not be negative");
  for (double t : c.output_list)
    check(t >= c.time_begin && t <= c.time_end, "Snapshots.output_list", "times must lie within the run");
  return c;
}

}  // namespace arena
