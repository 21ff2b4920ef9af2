# The measured explanation of every stress cell that does not run (analysis/stress_known.py).
# Per scene: the schemes (and kernels, if not all) and the outcome explained, the mechanism as
# measured, how the published scheme behaves on the same problem, and where the measurements are.
# The matrix and the report print the entry beside its cell; a failing cell without one is
# "not explained".
noh:
  - schemes: [du, da, pu]
    kernels: [cubic-spline, quintic-spline]
    outcome: wrong answer
    mechanism: error 0.754-0.760 against the 0.75 limit, the SPH schemes' common under-dense, wall-heated centre at N = 20; the kernel moves it by 0.01
    published: SWIFT's own PU scores 0.749 with wendland-c2 at N = 20 (bench/swift_reference.md); the error falls with N (0.59 at N = 30, 0.46 at 40)
    see: 'stress/README.md, "noh, du / da / pu, cubic and quintic"'
  - schemes: [anarchy-pu]
    outcome: wrong answer
    mechanism: the viscosity's signal speed, the mean of the two particles' neighbourhood maxima, smears the shock; with the pair signal speed, alpha 0.8 and no diffusion the error is PU's 0.750
    published: the same; SWIFT's own ANARCHY-PU scores 0.859 / 0.753 / 0.631 at N = 20 / 30 / 40 against its PU's 0.749 / 0.587 / 0.455, the arena's equal to 4 digits (bench/swift_reference.md)
    see: 'stress/README.md, "noh, anarchy-pu"'
gresho-long:
  - schemes: [du, da, pu, anarchy-pu]
    kernels: [cubic-spline, wendland-c2]
    outcome: wrong answer
    mechanism: SPH's Gresho error grows with time from its E0 noise on a jittered lattice; at t = 3 (three turnovers) L1 reaches 1.03-1.08 (quintic 0.95-0.98, GIZMO 0.94-0.95)
    published: the same; Borrow et al. run the vortex to t = 3 to show where SPH breaks down
    see: 'stress/README.md, "gresho-long, SPH schemes with cubic and wendland-c2"'
cold-collapse:
  - schemes: [gizmo-mfm]
    outcome: failed check
    mechanism: the nearly dissipation-free infall falls 2.6x deeper than SPH's (E_pot -12.5 against -4.9) and the bounce shock throws the second-outermost lattice shell out at v_r 8.4 (21 % of the mass unbound); the ejected gas outgrows the scene's h_max = 0.5 (with h_max = 4 the run ends at t = 1.3, energy drift 0.9 %)
    published: the same; SWIFT's own GIZMO-MFM ejects the same shell (v_r 8.45, 21 % unbound, the same 48 particles at h_max) and goes on only because it has no h_max check (bench/swift_reference.md)
    see: 'stress/README.md, "cold-collapse, gizmo-mfm: why the bounce throws the outer shell out"'
  - schemes: [gizmo-mfv]
    outcome: wrong answer
    mechanism: energy drift 0.19-0.29 at the bounce from MFV's one-sided mass fluxes between time bins and the gravity work of those fluxes (mass +0.5 %), on top of the ejection GIZMO-MFM shows
    published: worse; SWIFT's own GIZMO-MFV drains outer particles to zero mass from t = 0.05 and loses 21.8 % of the mass with a 55 % energy drift (bench/swift_reference.md)
    see: 'stress/README.md, "cold-collapse, gizmo-mfm and gizmo-mfv: the bounce"'
