# Woodward-Colella interacting blast waves (P = 1000 | 0.01 | 100, rho = 1), mirrored in a
# periodic tube of length 2 (x = 0 and 1 are symmetry planes, i.e. the reflecting walls).
# 24 cells per unit length, 12 across (half the cross-section stays wider than the quintic
# kernel support in the rarefied gas): 6912 particles. t_end 0.038 (the classic).
title: Two interacting blast waves
ic: blast2 --n 24 --n-cross 12
check:
  kind: conservation      # no exact solution: health and conservation only
  # Every scheme here conserves energy and momentum up to the time integration; pu measures
  # 9e-4 (48 cells per unit). 1 % marks energy made or lost by the scheme, not round-off.
  max_energy_drift: 0.01
  max_momentum_drift: 0.01
