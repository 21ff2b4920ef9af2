# The Gresho-Chan vortex of the paper run on to t = 3, where the paper says SPH breaks down.
# Exact: the static vortex, v_phi(R) unchanged. N = 12 (1728 particles): t = 3 costs 3x the
# paper's run, so one size below its smallest N keeps the matrix within an hour.
title: Gresho vortex to t = 3
ic: gresho --glass {grid12} --n 12
sets:
  TimeIntegration.time_end: 3.0
check:
  kind: gresho
  region: [0.02, 0.6]     # the paper's annulus
  # Relative L1 of v_phi. 1.0 is the error of no vortex at all (v = 0): above it the answer is
  # no better than that. pu on the N = 16 lattice measures 0.42 at t = 0.2, 0.66 at t = 1, 1.01 at t = 3.
  max_error: 1.0
  max_energy_drift: 0.02
