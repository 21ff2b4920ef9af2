"""Rewrites the generated block of docs/parameters.md from the engine's own key table.

    /usr/bin/python3 -m toolbox.docs [--arena build/bin/arena] [--check]

The block between ``<!-- BEGIN arena params --markdown -->`` and ``<!-- END ... -->`` is the
output of ``arena params --markdown`` (core/parameter_registry.cpp); engine/tests/test_docs.cpp
fails when the two differ. --check: exit 1 if the file would change (nothing written).
"""

from __future__ import annotations

import argparse
import subprocess
import sys

from toolbox.atomic import write_text
from toolbox.engine import ROOT, arena_binary

DOC = ROOT / "docs" / "parameters.md"
WHAT = "arena params --markdown"


def with_table(text: str, table: str) -> str:
    """``text`` with the block between the markers replaced by ``table``."""
    begin, end = f"<!-- BEGIN {WHAT} -->\n", f"<!-- END {WHAT} -->"
    b, e = text.find(begin), text.find(end)
    if b < 0 or e < b:
        raise ValueError(f"{DOC}: no '{begin.strip()}' ... '{end}' block")
    return text[:b + len(begin)] + table + text[e:]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--arena", default=str(arena_binary()))
    ap.add_argument("--check", action="store_true", help="exit 1 if docs/parameters.md is out of date")
    args = ap.parse_args(argv)
    table = subprocess.run([args.arena, "params", "--markdown"], capture_output=True, text=True,
                           check=True, timeout=30).stdout
    text = DOC.read_text(encoding="utf-8")
    try:
        new = with_table(text, table)
    except ValueError as exc:
        print(exc, file=sys.stderr)
        return 1
    if new == text:
        return 0
    if args.check:
        print(f"{DOC}: out of date (python3 -m toolbox.docs rewrites it)", file=sys.stderr)
        return 1
    write_text(DOC, new)
    print(f"{DOC}: key table rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
