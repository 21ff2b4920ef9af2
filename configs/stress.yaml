# The numerical-stability stress suite (issue 8): every scheme x kernel on eight scenes harder than
# the paper's (stress/<scene>.yaml: IC, engine overrides, the limits that define a wrong answer).
#   snakemake --cores 2 --configfile configs/stress.yaml   -> results/stress/report/index.html
# No paper tests run in this study (tests: {}); the report has the stress-matrix section only.
# Cost: SPH runs take 5-50 s each, GIZMO runs 10x that on a shared 2-core box (one run at a time).
# Within an hour, narrow the GIZMO kernels (measured: stress/README.md):
#   --config 'stress={kernels_by_scheme: {gizmo-mfm: [wendland-c2], gizmo-mfv: [wendland-c2]}}'
# To keep a rebuild of build/ from changing the engine under a long matrix, run a copy:
#   --config engine="{build: false, binary: /path/to/copy/of/arena}"
study: stress
schemes: available
kernels: [cubic-spline, quintic-spline, wendland-c2]
eta: 1.2348
threads: 1
tests: {}
report:
  title: "SPH Arena: numerical-stability stress suite"
  muted: []
engine: {build: true, binary: build/bin/arena, stamp: version}
stress:
  scenes: [sedov-hard, noh, sod-hard, blast2, gresho-long, noisy-glass, kh-supersonic, cold-collapse]
  scene_dir: stress
  jitter: 0.05        # the lattices the scenes start from: +-0.05 dx per axis (ics grid --jitter)
  seed: 0
  timeout: 600        # wall seconds per run; a run killed there is the result "timeout"
  nice: 10
