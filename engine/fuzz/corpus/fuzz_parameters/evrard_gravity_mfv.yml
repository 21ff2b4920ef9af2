Scheme: {name: gizmo-mfv, kernel: cubic-spline}
TimeIntegration: {time_end: 0.8, dt_max: 0.01, timestep_limiter: false}
InitialConditions: {file_name: evrard.hdf5, periodic: false}
Snapshots: {basename: evrard, output_dir: /tmp/out, output_list: [0.1, 0.4, 0.8]}
Statistics: {delta_time: 0.01}
Gravity: {enabled: true, G: 1.0, softening: 0.02, opening_angle: 0.5, eta: 0.025, relative_opening_tolerance: 0.003, max_opening_angle: 0.7}
SPH: {h_max: 0.5}
Health: {max_mass_drift: 1.0e-12, max_momentum_drift: 1.0e-3, max_vacuum_fraction: 0.01}
