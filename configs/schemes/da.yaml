# Fixed engine parameters of DA (density-entropy SPH, SWIFT Gadget2; docs/physics.md 2.0, 2.2).
# Applied unchanged (arena run --set) to every glass and every test run of this scheme; never tuned per test.
SPH:
  viscosity_alpha: 0.8      # fixed artificial viscosity alpha, docs/physics.md 2.0
