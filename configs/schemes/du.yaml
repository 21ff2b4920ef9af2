# Fixed engine parameters of DU (density-energy SPH, SWIFT Minimal; docs/physics.md 2.0-2.1).
# Applied unchanged (arena run --set) to every glass and every test run of this scheme; never tuned per test.
SPH:
  viscosity_alpha: 0.8      # fixed artificial viscosity alpha (Balsara-switched), docs/physics.md 2.0
