# Sod-like tube with a pressure ratio of 10^5 (P_L = 1, P_R = 1e-5; rho 1 | 1/8 as Sod):
# a Mach ~ 900 shock into nearly cold gas. Label 8 (left 16^3 x 2, right 8^3 x 2, 9216
# particles). t_end 0.15: the periodic copy's waves stay outside [0.3, 1.7].
title: Sod tube, P_L/P_R = 1e5
ic: sod --glass-high {grid16} --glass-low {grid8} --n 8 --p-right 1e-5 --t-end 0.15
check:
  kind: riemann
  left: {rho: 1.0, p: 1.0}
  right: {rho: 0.125, p: 1.0e-5}
  x0: 1.0
  margin: 0.05            # region: rarefaction head - 0.05 to the shock + 0.05
  quantity: density
  # Relative L1 of rho over the wave region; pu measures 0.10. Above 0.25 the shock or the
  # contact (density jump 4 and 0.75) is far from its place or its height: wrong.
  max_error: 0.25
  max_energy_drift: 0.02
