# 3D Noh implosion: cold gas (P0 = 1e-6) falling in at speed 1; an infinitely strong shock.
# Exact: r_s = t/3, rho = 64 behind it (analysis/exact/noh.py). 20 lattice cells over the
# diameter (4224 particles); at t = 0.6 about half the mass is shocked.
title: Noh implosion
ic: noh --n 20
check:
  kind: noh
  quantity: density
  region: [0.25, 0.85]    # in units of r_s: the plateau, without the wall-heated centre
  # Relative L1 of rho against 64: 0.75 means the shocked gas is on average below 16 rho0,
  # the pre-shock density just ahead of the shock, i.e. no net compression at the shock.
  max_error: 0.75
  max_energy_drift: 0.02
