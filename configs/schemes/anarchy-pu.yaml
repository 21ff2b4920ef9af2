# Fixed engine parameters of ANARCHY-PU (docs/physics.md 2.4, table of SWIFT@2019 src/hydro_properties.c).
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
  # Off, as in SWIFT@HEAD's ANARCHY-PU. With it on (docs/physics.md 2.3 calls it normative), the switch
  # sends alpha to 2 within one step as the Sedov front reaches gas at u = 1.5e-6; du/dt jumps to
  # 1e2-1e4 and 0.1 u/(du/dt) dips to 3.5e-11, below the test's dt_min = 1e-9, so Sedov N = 32
  # stops at t = 2.0e-4 (exit 2). The paper's Fig. 2 shows that run reaching t = 0.05, so its
  # ANARCHY-PU cannot have applied the condition there. PU keeps it (configs/schemes/pu.yaml).
  u_change_timestep: false
