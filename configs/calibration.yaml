# Calibration runs of the cost model (pipelines/cost_model.py, configs/cost_calibration.json):
# every scheme on every test at the small labels (N = 16, Sod 8) plus Sedov at N = 32, one thread
# per run (core-seconds from the engine's CPU time, engine_cpu.json, which a loaded machine
# changes far less than the wall time). Refresh (bench/cost_model.md says what else goes in):
#   nice -n 10 snakemake --cores 2 --until run --configfile configs/calibration.yaml
#   nice -n 10 snakemake --cores 2 --until run --configfile configs/calibration_kernels.yaml
#   /usr/bin/python3 -m pipelines.cost_model calibrate results/calib results/calib_kernels \
#       --steps-from bench/study_time.md   # keeps the file's parallel, faithful_glass_steps, notes
study: calib
schemes: [du, da, pu, anarchy-pu, gizmo-mfm, gizmo-mfv]
kernels: [wendland-c2]
eta: 1.2348
threads: 1
tests:
  sedov:  {n: [16, 32], fiducial: 32}
  gresho: {n: [16], fiducial: 16}
  sod:    {n: [8], fiducial: 8}
  evrard: {n: [16], fiducial: 16}
glass: {mode: fast, damping_crossings: null, end_crossings: null, jitter: 0.001, seed: 0, scheme: pu}
evrard_reference: {shells: 16000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report: {title: "SPH Arena: cost-model calibration runs", muted: []}
engine: {build: true, binary: build/bin/arena, stamp: version}
scan: []
