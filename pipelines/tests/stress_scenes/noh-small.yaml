# The pipeline test's Noh: 12 cells over the diameter, to t = 0.6 (a few seconds).
title: Noh implosion (small)
ic: noh --n 12
check: {kind: noh, quantity: density, region: [0.25, 0.85], max_error: 0.95, max_energy_drift: 0.02}
