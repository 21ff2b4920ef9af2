"""Score records: reading JSON records or a scores CSV, flattening, writing the CSV.

A record is the JSON object written by ``score`` (analysis/score.py).  The scores CSV
is "long": one row per (run, region) with the columns :data:`CSV_COLUMNS`.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

from analysis.atomic import write_text

CSV_COLUMNS = [
    "test", "scheme", "kernel", "n", "num_particles", "region", "l1",
    "wall_seconds", "steps", "particle_updates", "time",
]


@dataclass(frozen=True)
class ScoreRow:
    """One L1 value of one run in one region."""

    test: str
    scheme: str
    kernel: str
    n: int
    num_particles: int | None
    region: str
    l1: float
    wall_seconds: float | None
    steps: int | None = None
    particle_updates: int | None = None
    time: float | None = None

    @property
    def particle_number(self) -> float:
        """Total particle number (num_particles, else n^3, or 18 n^3 for Sod)."""
        if self.num_particles:
            return float(self.num_particles)
        return float((18 if self.test == "sod" else 1) * self.n**3)


def _num(value: Any, kind: type = float) -> Any:
    if value is None or value == "":
        return None
    try:
        out = kind(float(value)) if kind is int else kind(value)
    except (TypeError, ValueError):
        return None
    if isinstance(out, float) and math.isnan(out):
        return None
    return out


def rows_from_record(record: dict[str, Any]) -> list[ScoreRow]:
    """Flatten one JSON record into one row per region."""
    rows = []
    for region, l1 in (record.get("l1") or {}).items():
        rows.append(ScoreRow(
            test=str(record.get("test")), scheme=str(record.get("scheme")),
            kernel=str(record.get("kernel")), n=int(record.get("n") or 0),
            num_particles=_num(record.get("num_particles"), int), region=region,
            l1=float("nan") if l1 is None else float(l1),
            wall_seconds=_num(record.get("wall_seconds")), steps=_num(record.get("steps"), int),
            particle_updates=_num(record.get("particle_updates"), int),
            time=_num(record.get("time")),
        ))
    return rows


def rows_from_csv(text: str) -> list[ScoreRow]:
    """Rows of a long scores CSV (wide CSVs with l1_<region> columns are accepted too)."""
    reader = csv.DictReader(io.StringIO(text))
    rows: list[ScoreRow] = []
    for line in reader:
        if "region" in line and "l1" in line:
            regions = {line["region"]: line["l1"]}
        else:
            regions = {k[3:]: v for k, v in line.items() if k.startswith(("l1_", "l1."))}
        record = dict(line)
        record["l1"] = {k: (_num(v) if _num(v) is not None else float("nan")) for k, v in regions.items()}
        rows.extend(rows_from_record(record))
    return rows


def load_rows(paths: Iterable[str | Path]) -> list[ScoreRow]:
    """Rows from JSON record files (one record or a list) and/or scores CSV files."""
    rows: list[ScoreRow] = []
    for path in paths:
        text = Path(path).read_text(encoding="utf-8")
        if str(path).endswith(".csv"):
            rows.extend(rows_from_csv(text))
            continue
        data = json.loads(text)
        for record in data if isinstance(data, list) else [data]:
            rows.extend(rows_from_record(record))
    return rows


def write_scores_csv(path: str | Path, rows: Iterable[ScoreRow]) -> None:
    """Atomically write the long scores CSV."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for r in rows:
        writer.writerow(["" if getattr(r, c) is None else getattr(r, c) for c in CSV_COLUMNS])
    write_text(path, buffer.getvalue())
