#!/usr/bin/python3
"""Entry point: ``/usr/bin/python3 -m ics <subcommand> ...`` (see ics/README.md)."""
import sys

from .cli import main

sys.exit(main())
