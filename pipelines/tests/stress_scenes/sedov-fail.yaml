# Fails on purpose: the hot particles need dt < dt_min = 1e-3 at once (arena exits 2).
title: Sedov with dt_min 1e-3 (fails)
ic: sedov --glass {grid12} --n 12 --energy 1000 --p0 1e-10 --t-end 0.0015811
sets:
  TimeIntegration.dt_min: 0.001
  TimeIntegration.dt_max: 0.001
check: {kind: sedov, energy: 1000.0, p0: 1.0e-10, max_error: 1.5}
