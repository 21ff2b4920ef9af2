# Full study of the paper: six schemes x three kernels x N in {16, 32, 64} x four tests,
# faithful glasses (t = 100, docs/physics.md 5.1). Sod labels 16, 32, 64 need glasses up to 128^3.
# Very long on a 2-core machine: price it first with `bash scripts/plan.sh --configfile configs/full.yaml`.
study: full
schemes: [du, da, pu, anarchy-pu, gizmo-mfm, gizmo-mfv]
kernels: [cubic-spline, quintic-spline, wendland-c2]
eta: 1.2348
threads: 2
# Threads per job by size (label side -> threads; a job takes the entry of the largest side <= its
# particles^(1/3)): a 128^3 glass asks a whole 64-core node. Snakemake caps them at --cores.
threads_by_n: {16: 2, 32: 4, 64: 16, 128: 64}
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
  # Sizes built by tiling instead (ics glass-tile): (k base)^3 = k^3 copies of the faithful base^3
  # glass, then a damped relaxation of relax_crossings spacing crossing times. Faithful here: 16, 32.
  # Tiled 16^3 vs faithful 32^3 at N = 32: bench/tiled_glass.md. null: every size faithful.
  tile: {sizes: [64, 128], base: 32, relax_crossings: 20}
evrard_reference: {shells: 16000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report:
  title: "SPH Arena: full study (paper configuration)"
  muted: [da, gizmo-mfv]
engine: {build: true, binary: build/bin/arena, stamp: version}
scan: []
