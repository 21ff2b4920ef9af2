# Uniform cold sphere (M = R = G = 1, E_therm = 1e-3 |E_pot|) collapsing under self-gravity:
# free-fall time 1.11, then a bounce. 16 lattice cells over the diameter. t_end 1.3.
title: Cold collapse with gravity
ic: cold-collapse --n 16
check:
  kind: conservation
  # Drift of E_tot over the run in units of E_kin + E_therm + |E_pot| at t = 0. Around the
  # bounce ~9 |E_pot(0)| moves between kinetic, thermal and potential energy (pu at 20 cells
  # across: largest drift 3.7 % at t = 1.13, 0.2 % at the end); 5 % is ~0.5 % of the energy
  # in play at the bounce.
  max_energy_drift: 0.05
  max_momentum_drift: 0.01
