# Explains du's failure of sedov-fail only: pu's stays "not explained" in the report.
sedov-fail:
  - schemes: [du]
    outcome: failed check
    mechanism: dt_min 1e-3 is above the hot particles' CFL step
    published: a parameter choice, not a scheme property
