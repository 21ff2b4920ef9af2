"""Score records, the one model of a scored run: loading, ordering, the study's scores CSV, and
the flat rows the convergence figure plots.

A record is the JSON object ``analysis score`` writes (analysis/score.py), extended by the
pipeline (pipelines/tools.py score) with ``label``, ``variant``, ``scan_parameter``,
``scan_value``, ``status`` and ``reason``; a failed run has status "failed" and no L1 values.
The scores CSV has one row per run: :data:`CSV_COLUMNS`, then ``l1_<region>`` per region.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from toolbox.atomic import write_text
from toolbox.engine import scheme_rank

TEST_ORDER = ("sedov", "gresho", "sod", "evrard")
#: Scored regions per test, in display order (analysis/norms.py).
REGIONS = {"sedov": ["shell"], "gresho": ["annulus"], "evrard": ["shell"],
           "sod": ["rarefaction", "contact", "shock", "tube"]}
BASE = "base"  # the variant of an unscanned run

CSV_COLUMNS = ["label", "test", "scheme", "kernel", "n", "variant", "scan_parameter",
               "scan_value", "status", "reason", "num_particles", "threads", "wall_seconds",
               "steps", "particle_updates"]


def normalise(rec: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``rec`` with ``variant`` (default "base"), L1 values as float or None (NaN is
    None), ``status`` (default "ok" when it has an L1 value, else "failed") and ``label``."""
    rec = dict(rec)
    rec["variant"] = rec.get("variant") or BASE
    rec["l1"] = {k: None if v is None or v == "" or _nan(v) else float(v)
                 for k, v in (rec.get("l1") or {}).items()}
    if not rec.get("status"):
        rec["status"] = "ok" if any(v is not None for v in rec["l1"].values()) else "failed"
    if not rec.get("label"):
        label = f"{rec.get('test')}/{rec.get('scheme')}/{rec.get('kernel')}/n{rec.get('n')}"
        rec["label"] = label if rec["variant"] == BASE else f"{label}/{rec['variant']}"
    return rec


def _nan(value: Any) -> bool:
    try:
        return math.isnan(float(value))
    except (TypeError, ValueError):
        return False


def load_records(paths: Iterable[str | os.PathLike[str]]) -> list[dict[str, Any]]:
    """Records from JSON files (one record or a list per file) and/or scores CSVs, normalised,
    in the study's order (:func:`record_key`)."""
    records: list[dict[str, Any]] = []
    for path in paths:
        text = Path(path).read_text(encoding="utf-8")
        if str(path).endswith(".csv"):
            data = [_record_from_csv_row(row) for row in csv.DictReader(io.StringIO(text))]
        else:
            data = json.loads(text)
        records += [normalise(rec) for rec in (data if isinstance(data, list) else [data])]
    records.sort(key=record_key)
    return records


def _record_from_csv_row(row: dict[str, str]) -> dict[str, Any]:
    rec: dict[str, Any] = {k: (v if v != "" else None) for k, v in row.items() if not k.startswith("l1_")}
    rec["l1"] = {k[3:]: v for k, v in row.items() if k.startswith("l1_") and v != ""}
    return rec


def record_key(rec: dict[str, Any]) -> tuple:
    """Test order, base runs before scans, scheme order (`arena list`), kernel, n, scan value."""
    test = str(rec.get("test"))
    return (TEST_ORDER.index(test) if test in TEST_ORDER else 9, test,
            rec.get("variant") != BASE, str(rec.get("scan_parameter") or ""),
            scheme_rank(str(rec.get("scheme"))), str(rec.get("scheme")), str(rec.get("kernel")),
            int(float(rec.get("n") or 0)), value_key(rec.get("scan_value")))


def value_key(value: Any) -> tuple:
    """Sort key of a scanned value: numbers by value, then text."""
    try:
        return (0, float(value), "")
    except (TypeError, ValueError):
        return (1, 0.0, str(value or ""))


def regions_of(records: list[dict[str, Any]]) -> list[str]:
    """Every region present in ``records``, in the display order of REGIONS."""
    order = list(dict.fromkeys(r for t in TEST_ORDER for r in REGIONS[t]))
    present = {k for rec in records for k in (rec.get("l1") or {})}
    return [r for r in order if r in present] + sorted(present - set(order))


def write_scores_csv(path: str | os.PathLike[str], records: list[dict[str, Any]]) -> None:
    """The study's scores CSV, atomically: one row per run, CSV_COLUMNS then ``l1_<region>``."""
    regions = regions_of(records)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS + [f"l1_{r}" for r in regions])
    for rec in records:
        row = ["" if rec.get(c) is None else rec.get(c) for c in CSV_COLUMNS]
        row += ["" if rec["l1"].get(r) is None else repr(rec["l1"][r]) for r in regions]
        writer.writerow(row)
    write_text(path, buffer.getvalue())


@dataclass(frozen=True)
class ScoreRow:
    """One L1 value of one run in one region (a point of the convergence figure)."""

    test: str
    scheme: str
    kernel: str
    n: int
    num_particles: int | None
    region: str
    l1: float
    wall_seconds: float | None
    steps: int | None = None

    @property
    def particle_number(self) -> float:
        """Total particle number (num_particles, else n^3, or 18 n^3 for Sod)."""
        if self.num_particles:
            return float(self.num_particles)
        return float((18 if self.test == "sod" else 1) * self.n**3)


def _num(value: Any, kind: type = float) -> Any:
    if value is None or value == "" or _nan(value):
        return None
    try:
        return int(float(value)) if kind is int else float(value)
    except (TypeError, ValueError):
        return None


def load_rows(paths: Iterable[str | Path]) -> list[ScoreRow]:
    """One row per (run, region) with an L1 value, from JSON records and/or scores CSVs."""
    return [ScoreRow(test=str(rec.get("test")), scheme=str(rec.get("scheme")),
                     kernel=str(rec.get("kernel")), n=_num(rec.get("n"), int) or 0,
                     num_particles=_num(rec.get("num_particles"), int), region=region,
                     l1=float("nan") if l1 is None else l1,
                     wall_seconds=_num(rec.get("wall_seconds")), steps=_num(rec.get("steps"), int))
            for rec in load_records(paths) for region, l1 in rec["l1"].items()]
