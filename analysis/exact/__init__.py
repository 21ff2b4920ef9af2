"""Exact and reference solutions: Sedov, Sod (Toro), Gresho, Evrard (1D Lagrangian)."""
