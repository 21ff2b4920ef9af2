# Tiny stress study for the pipeline test (pipelines/tests/test_stress_pipeline.py): two schemes,
# one kernel, three small scenes (pipelines/tests/stress_scenes), one of which fails on purpose.
study: stress_tiny
schemes: [du, pu]
kernels: [wendland-c2]
eta: 1.2348
threads: 1
tests: {}
report: {title: "SPH Arena: tiny stress-suite test", muted: []}
engine: {build: false, binary: build/bin/arena, stamp: version}
stress:
  scenes: [noh-small, sod-hard-small, sedov-fail]
  scene_dir: pipelines/tests/stress_scenes
  jitter: 0.05
  timeout: 300
  nice: 10
