# Fixed engine parameters of PU (pressure-energy SPH, Hopkins 2013; docs/physics.md 2.0, 2.3).
# Applied unchanged (arena run --set) to every glass and every test run of this scheme; never tuned per test.
SPH:
  viscosity_alpha: 0.8      # fixed artificial viscosity alpha, docs/physics.md 2.0
  u_change_timestep: true   # SWIFT@2019 |0.1 u/du/dt| time-step condition (normative), docs/physics.md 2.3
