"""SPH Arena analysis: exact solutions, L1 norms, scoring and plots.

Run as ``/usr/bin/python3 -m analysis <subcommand>`` from the repository root;
``/usr/bin/python3 -m analysis --help`` lists the sub-commands.  All quantities
are in code units (cgs-1, docs/physics.md 1.1) unless a docstring says otherwise.
"""

__version__ = "1.0.0"
