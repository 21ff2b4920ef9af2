# Calibration runs of the two other kernels (their throughput relative to Wendland C2).
# One thread per run; a companion of configs/calibration.yaml, which says how to run them.
study: calib_kernels
schemes: [du, pu]
kernels: [cubic-spline, quintic-spline]
eta: 1.2348
threads: 1
tests:
  sedov:  {n: [16], fiducial: 16}
  gresho: {n: [16], fiducial: 16}
glass: {mode: fast, damping_crossings: null, end_crossings: null, jitter: 0.001, seed: 0, scheme: pu}
evrard_reference: {shells: 16000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report: {title: "SPH Arena: cost-model calibration runs", muted: []}
engine: {build: true, binary: build/bin/arena, stamp: version}
scan: []
