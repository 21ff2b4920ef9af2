# Default study (the one-command study: `snakemake --cores 2`).
# Every scheme the engine lists (`arena list`) on every test at N = 16 and 32 (Sod labels 8 and 16),
# Wendland C2, fast glasses. Outputs in results/<study>/, logs in logs/<study>/.
study: study

# "available" = the schemes of `build/bin/arena list` (falls back to configs/schemes/*.yaml when
# the binary does not exist yet); or an explicit list such as [du, pu].
schemes: available
kernels: [wendland-c2]
eta: 1.2348                 # SPH.resolution_eta (docs/physics.md 1.4)
threads: 2                  # OpenMP threads per engine run; with --cores 2, one run at a time

# Resolution labels per test (Sod label N = right glass N^3, left (2N)^3) and the fiducial label
# (profile figure, star in the convergence figure, "lowest error" summary).
# End times, dt_max, the limiter, gravity ... come from the ics tools' parameter files.
tests:
  sedov:  {n: [16, 32], fiducial: 32}
  gresho: {n: [16, 32], fiducial: 32}
  sod:    {n: [8, 16],  fiducial: 16}
  evrard: {n: [16, 32], fiducial: 32}

glass:
  mode: fast                # ics glass-params --mode (fast: damped relaxation; faithful: docs/physics.md 5.1)
  damping_crossings: null   # fast mode only; null = the ics default
  end_crossings: null
  jitter: 0.001             # ics grid --jitter
  seed: 0
  # One glass per (kernel, N), relaxed by PU and shared by every scheme: GIZMO's own glasses take
  # 4x the steps of an SPH glass at 2.3x the cost per update, and would be most of the study's
  # time. null: each scheme relaxes its own glass, as the paper does (configs/full.yaml).
  scheme: pu

evrard_reference: {shells: 16000}    # analysis evrard-reference --shells
score: {sod_variant: exact, gresho_radius: cylindrical}
report:
  title: "SPH Arena: default study"
  muted: [da, gizmo-mfv]              # drawn faintly in the convergence figures, as in the paper

engine:
  build: true               # false: use the existing binary, no cmake rule
  binary: build/bin/arena   # relative to the repository
  stamp: version            # version (= sources): sha256 of the engine sources' content; hash: + sha256 of the binary

scan: []                    # parameter scans; see configs/scan_eta.yaml
