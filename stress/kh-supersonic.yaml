# Supersonic shear layer: a band moving at +dv/2 in a medium at -dv/2, dv = 1.5 c_s (rho = 1,
# P = 1 everywhere), seeded with a 5 % sin(4 pi x) v_y mode. 24 x 24 x 8 lattice (4608 particles),
# t_end 1.
title: Supersonic Kelvin-Helmholtz (Mach 1.5)
ic: kh --n 24 --layers 8 --mach 1.5
check:
  kind: conservation      # no exact solution: health and conservation only
  max_energy_drift: 0.01  # pu measures 6e-4 (32 x 32 x 8)
  max_momentum_drift: 0.01
