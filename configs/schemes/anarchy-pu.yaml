# Fixed engine parameters of ANARCHY-PU (PHYSICS.md 2.4, table of SWIFT@2019 src/hydro_properties.c).
# Applied unchanged (arena run --set) to every glass and every test run of this scheme; never tuned per test.
SPH:
  viscosity_alpha: 0.1        # initial alpha
  viscosity_alpha_max: 2.0
  viscosity_alpha_min: 0.0
  viscosity_length: 0.25      # ell, decay length in units of H/c
  diffusion_alpha: 0.0        # initial alpha_D
  diffusion_beta: 0.01
  diffusion_alpha_max: 1.0
  diffusion_alpha_min: 0.0
  u_change_timestep: true     # SWIFT@2019 |0.1 u/du/dt| time-step condition, PHYSICS.md 2.3
