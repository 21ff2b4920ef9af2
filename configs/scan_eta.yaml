# Example parameter scan: the Sedov blast at N = 16 with SPH.resolution_eta in {1.2, 1.2348, 1.3}
# for every scheme (Wendland C2, fast glasses). The scanned value is applied at the run stage
# (arena run --set), on this study's own glasses and ICs (results/scan_eta/); each run is labelled
# <test>/<scheme>/<kernel>/n<N>/<parameter>=<value>. The report gets L1 and runtime against the value.
#   snakemake --cores 2 --configfile configs/scan_eta.yaml
study: scan_eta
schemes: available
kernels: [wendland-c2]
eta: 1.2348
threads: 2
tests:
  sedov: {n: [16], fiducial: 16}
glass:
  mode: fast
  damping_crossings: null
  end_crossings: null
  jitter: 0.001
  seed: 0
evrard_reference: {shells: 16000}
score: {sod_variant: exact, gresho_radius: cylindrical}
report:
  title: "SPH Arena: resolution_eta scan (Sedov, N = 16)"
  muted: []
engine: {build: true, binary: build/bin/arena, stamp: version}
scan:
  - parameter: SPH.resolution_eta
    values: [1.2, 1.2348, 1.3]
    tests: [sedov]
    schemes: available
    kernels: [wendland-c2]
    n: [16]
