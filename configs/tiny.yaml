# Tiny study for the pipeline test (pipelines/tests): the smallest N that runs (N = 8; a 4^3 glass
# has a kernel support larger than half the box and the engine rejects it), Sod label 8
# (glasses 16^3 and 8^3), two schemes, every test. Short fast glasses (20 crossing times: they stop
# near the peak of the lattice-to-glass kinetic energy, so they are NOT relaxed; the scores test the
# pipeline, not the schemes). A few minutes on 2 cores.
# Evrard runs with gravity; to skip it (e.g. an engine without gravity) delete its line under tests.
study: tiny
schemes: [du, pu]
kernels: [wendland-c2]
eta: 1.2348
threads: 1
tests:
  sedov:  {n: [8], fiducial: 8}
  gresho: {n: [8], fiducial: 8}
  sod:    {n: [8], fiducial: 8}
  evrard: {n: [8], fiducial: 8}
glass:
  mode: fast
  damping_crossings: 5
  end_crossings: 20
  jitter: 0.001
  seed: 0
evrard_reference: {shells: 4000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report:
  title: "SPH Arena: tiny pipeline-test study"
  muted: []
engine: {build: true, binary: build/bin/arena, stamp: version}
scan:
  - parameter: SPH.resolution_eta
    values: [1.2, 1.3]
    tests: [sedov]
    schemes: [du, pu]
    n: [8]
  # A run that fails on purpose (the hot Sedov particles need dt < dt_min at t = 0, arena exits 2):
  # exercises the failed-run path; the report must show it as FAILED and still be built.
  - parameter: TimeIntegration.dt_min
    values: [0.009]
    tests: [sedov]
    schemes: [du]
    n: [8]
