Scheme: {name: da, kernel: cubic-spline}
TimeIntegration: {time_end: 2, time_begin: 1}
InitialConditions: {file_name: glass.hdf5, periodic: true}
Relaxation: {damping_time: 0.1, quench_damping_time: 0.5, quench_start_time: 1.5}
Snapshots: {delta_time: 0.25}
