"""Publication plots (matplotlib, Agg backend): profiles, glass energy, convergence."""
