# Full study of the paper: six schemes x three kernels x N in {16, 32, 64} x four tests,
# faithful glasses (t = 100, docs/physics.md 5.1). Sod labels 16, 32, 64 need glasses up to 128^3.
# Very long on a 2-core machine: plan with `snakemake -n --configfile configs/full.yaml`.
study: full
schemes: [du, da, pu, anarchy-pu, gizmo-mfm, gizmo-mfv]
kernels: [cubic-spline, quintic-spline, wendland-c2]
eta: 1.2348
threads: 2
tests:
  sedov:  {n: [16, 32, 64], fiducial: 32}
  gresho: {n: [16, 32, 64], fiducial: 32}
  sod:    {n: [16, 32, 64], fiducial: 16}
  evrard: {n: [16, 32, 64], fiducial: 32}
glass:
  mode: faithful
  damping_crossings: null
  end_crossings: null
  jitter: 0.001
  seed: 0
  scheme: null              # each scheme relaxes its own glass, as the paper does
evrard_reference: {shells: 16000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report:
  title: "SPH Arena: full study (paper configuration)"
  muted: [da, gizmo-mfv]
engine: {build: true, binary: build/bin/arena, stamp: version}
scan: []
