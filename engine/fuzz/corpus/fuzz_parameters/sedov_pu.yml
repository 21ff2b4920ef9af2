# A full parameter file in the study's layout (docs/parameters.md).
Scheme:
  name: pu
  kernel: wendland-c2
SPH:
  resolution_eta: 1.2348
  CFL_condition: 0.1
  h_tolerance: 1.0e-4
  h_max: 0.5
  h_min: 0.0
  max_ghost_iterations: 30
  max_volume_change: 1.4
  viscosity_alpha: 0.8
  u_change_timestep: true
TimeIntegration:
  time_begin: 0.0
  time_end: 0.1
  dt_min: 1.0e-10
  dt_max: 1.0e-2
  timestep_limiter: true
  global_timestep: false
InitialConditions:
  file_name: ../ics/sedov.hdf5
  periodic: true
  smoothing_length_scaling: 1.0
Neighbours:
  list_scale: 0
Snapshots:
  basename: sedov
  output_dir: out
  output_list: [0.05, 0.1]
  delta_time: 0.0
Statistics:
  delta_time: 0.001
Relaxation:
  damping_time: 0.0
Health:
  max_energy_drift: 0.01
  max_h_at_bounds_fraction: 0.01
Restarts:
  enabled: true
  delta_wall_seconds: 1800
  keep_at_end: false
