# Sedov blast with 10^3 x the energy over a 10^-4 x lower background (P0 = 1e-10): the hot
# particles' sound speed is ~500 against ~1e-5 outside, a contrast of 10^7 in time step.
# The end time is the paper's 0.05 / sqrt(1000), so the shock is again at r_s = 0.347.
title: Sedov, E0 = 1000, P0 = 1e-10
ic: sedov --glass {grid16} --n 16 --energy 1000 --p0 1e-10 --t-end 0.0015811
check:
  kind: sedov
  energy: 1000.0
  p0: 1.0e-10
  region: [0.5, 1.3]      # in units of r_s: the paper's 0.2 < r < 0.45 shell at t = 0.05
  # Relative L1 of P in the shell. The paper's own Sedov (E0 = 1) at this N = 16 measures
  # 0.94 (pu) and 0.64 (gizmo-mfm): the smeared shock dominates. Above 1.5 the answer is
  # clearly worse than the ordinary blast at the same resolution: wrong.
  max_error: 1.5
  max_energy_drift: 0.02  # 2 %: the paper-energy run drifts 0.1 % (pu) - 0.5 % (gizmo-mfm)
