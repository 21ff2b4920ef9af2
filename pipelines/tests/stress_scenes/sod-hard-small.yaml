# The pipeline test's 10^5 tube: label 6 (lattices 12^3 and 6^3, 3888 particles).
title: Sod tube, P_L/P_R = 1e5 (small)
ic: sod --glass-high {grid12} --glass-low {grid6} --n 6 --p-right 1e-5 --t-end 0.1
check:
  kind: riemann
  left: {rho: 1.0, p: 1.0}
  right: {rho: 0.125, p: 1.0e-5}
  quantity: density
  # So small a limit that every run is a wrong answer: exercises that path.
  max_error: 1.0e-4
