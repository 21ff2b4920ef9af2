Scheme:
  name: anarchy-pu
  kernel: quintic-spline
TimeIntegration:
  time_end: 1.0
InitialConditions:
  file_name: "gresho.hdf5"
Restarts:
  directory: restart
  enabled: false
