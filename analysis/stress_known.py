"""The measured explanations of stress cells that do not run (stress/known.yaml).

One mapping per scene; each entry names the schemes (and optionally the kernels) and the outcome
it explains, the mechanism as measured, and how the published scheme behaves on the same problem:

    noh:
      - schemes: [anarchy-pu]
        outcome: wrong answer
        mechanism: ...
        published: ...
        see: stress/README.md, "noh, anarchy-pu"

The file is read where the records are gathered (the matrix and the report), not by the runs, so
adding an explanation re-runs nothing. A cell that fails without an entry is "not explained".
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from analysis.stress import OUTCOMES
from toolbox.cli import read_yaml

FIELDS = {"schemes": list, "kernels": list, "outcome": str, "mechanism": str, "published": str, "see": str}
REQUIRED = ("schemes", "outcome", "mechanism", "published")
Known = dict[str, list[dict[str, Any]]]


def load_known(path: str | Path) -> Known:
    """The checked file; a malformed entry raises ValueError naming the file and the field."""
    known = read_yaml(path) or {}
    if not isinstance(known, dict):
        raise ValueError(f"{path}: must map scene names to lists of entries")
    for scene, entries in known.items():
        if not isinstance(entries, list):
            raise ValueError(f"{path}: {scene}: must be a list of entries")
        for i, entry in enumerate(entries):
            _check_entry(f"{path}: {scene}[{i}]", entry)
    return known


def _check_entry(where: str, entry: Any) -> None:
    if not isinstance(entry, dict):
        raise ValueError(f"{where}: must be a mapping")
    for key, value in entry.items():
        if key not in FIELDS:
            raise ValueError(f"{where}.{key}: unknown field (known: {', '.join(FIELDS)})")
        if not isinstance(value, FIELDS[key]) or not value:
            raise ValueError(f"{where}.{key}: must be a non-empty {FIELDS[key].__name__}")
        if isinstance(value, str) and "\n" in value.strip():
            raise ValueError(f"{where}.{key}: must be one line")
    missing = [k for k in REQUIRED if k not in entry]
    if missing:
        raise ValueError(f"{where}.{missing[0]}: missing")
    if entry["outcome"] not in OUTCOMES[1:]:
        raise ValueError(f"{where}.outcome: {entry['outcome']!r} is not one of {', '.join(OUTCOMES[1:])}")


def explanation(known: Known, record: dict[str, Any]) -> dict[str, str] | None:
    """The entry explaining this record's outcome (mechanism, published, see), or None."""
    for entry in known.get(record["scene"]) or []:
        if (record["scheme"] in entry["schemes"] and record["kernel"] in entry.get("kernels", [record["kernel"]])
                and entry["outcome"] == record["outcome"]):
            return {k: entry[k].strip() for k in ("mechanism", "published", "see") if k in entry}
    return None


def text(found: dict[str, str] | None) -> str:
    """One line for the report: the mechanism and the published behaviour, or "not explained"."""
    if not found:
        return "not explained"
    see = f" ({found['see']})" if found.get("see") else ""
    return f"mechanism: {found['mechanism']}; published scheme: {found['published']}{see}"
