# Uniform gas at rest (rho = 1, P = 1) on the lattice glass with 10 % position noise
# (uniform +-0.1 dx per axis). Exact answer: it stays uniform and at rest. t_end 1 (1.3
# box sound-crossing times).
title: Glass with 10 % noise
ic: noisy-glass --glass {grid16} --n 16 --noise 0.1 --seed 1
check:
  kind: uniform
  # The noisy IC's SPH density scatter is 0.044 (ics glass-quality): it must not grow.
  max_density_scatter: 0.04
  # Motions above a tenth of the sound speed: the gas is no longer at rest.
  max_v_rms_over_c_s: 0.1
  max_energy_drift: 0.01
