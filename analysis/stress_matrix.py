"""The stress matrix (scheme x kernel x scene): CSV, figure and the report's HTML section.

Input: the records of ``analysis stress-classify`` (analysis/stress.py). Each cell shows the
outcome (ran / wrong answer / failed check / timeout), the time of failure, and the error figure
where the scene has an exact answer; every failure gets its one-line explanation below the table.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from typing import Any, Iterable

from analysis import stress_known
from analysis.stress import OUTCOMES
from toolbox.atomic import write_text
from toolbox.engine import scheme_rank

SCENE_ORDER = ("sedov-hard", "noh", "sod-hard", "blast2", "gresho-long", "noisy-glass",
               "kh-supersonic", "cold-collapse")
COLOURS = {"ran": "#cfeccf", "wrong answer": "#ffe2a8", "failed check": "#f7b7b7",
           "timeout": "#d9c8ef"}
CSV_COLUMNS = ["scene", "scheme", "kernel", "outcome", "time_reached", "time_end", "error",
               "error_time", "energy_drift", "explanation", "mechanism", "wall_seconds", "steps",
               "num_particles"]


def load_stress_records(paths: Iterable[str | Path], known: str | Path | None = None) -> list[dict[str, Any]]:
    """Records in matrix order: scenes as in SCENE_ORDER (others in the order given), then
    schemes in `arena list` order, then kernels. With a `known` file (analysis/stress_known.py)
    each record that did not run carries its measured explanation, or None, as "known"."""
    records = [json.loads(Path(p).read_text(encoding="utf-8")) for p in paths]
    if known is not None:
        explained = stress_known.load_known(known)
        for r in records:
            r["known"] = None if r["outcome"] == "ran" else stress_known.explanation(explained, r)
    first = {}
    for i, r in enumerate(records):
        first.setdefault(r["scene"], i)
    return sorted(records, key=lambda r: (_rank(SCENE_ORDER, r["scene"]), first[r["scene"]],
                                          scheme_rank(r["scheme"]), r["scheme"], r["kernel"]))


def _rank(order: tuple[str, ...], item: str) -> int:
    return order.index(item) if item in order else len(order)


def scenes_of(records: list[dict[str, Any]]) -> list[str]:
    """Scenes in the order of the (sorted) records."""
    return list(dict.fromkeys(r["scene"] for r in records))


def rows_of(records: list[dict[str, Any]]) -> list[tuple[str, str]]:
    return sorted({(r["scheme"], r["kernel"]) for r in records},
                  key=lambda x: (scheme_rank(x[0]), x[0], x[1]))


def _g(value: Any, digits: int = 2) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return ""
    return f"{value:.{digits}g}"


def cell_text(rec: dict[str, Any]) -> str:
    """Short text of one matrix cell."""
    outcome = rec["outcome"]
    if outcome in ("failed check", "timeout"):
        word = "FAILED" if outcome == "failed check" else "TIMEOUT"
        t = rec.get("time_reached")
        return f"{word} t={_g(t, 3)}" if t is not None else word
    error = rec.get("error")
    figure = f" err {_g(error, 3)}" if error is not None else ""
    if outcome == "wrong answer":
        bad = [n for n, c in (rec.get("checks") or {}).items() if not c.get("ok")]
        if error is None and bad:
            figure = f" {bad[0]} {_g(rec['checks'][bad[0]]['value'], 3)}"
        return "WRONG" + figure
    return "ran" + figure


def counts(records: list[dict[str, Any]]) -> dict[str, int]:
    return {o: sum(r["outcome"] == o for r in records) for o in OUTCOMES}


def write_matrix_csv(path: str | Path, records: list[dict[str, Any]]) -> None:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    writer.writeheader()
    for r in records:
        row = {k: r.get(k) for k in CSV_COLUMNS}
        row["energy_drift"] = (r.get("figures") or {}).get("energy_drift")
        row["mechanism"] = "" if r["outcome"] == "ran" else stress_known.text(r.get("known"))
        writer.writerow({k: "" if v is None else v for k, v in row.items()})
    write_text(path, buf.getvalue())


def matrix_figure(records: list[dict[str, Any]], prefix: str | Path) -> Path:
    """PREFIX.png: one coloured cell per (scheme/kernel, scene) with its short text."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch, Rectangle

    from toolbox.atomic import save_figure

    scenes, rows = scenes_of(records), rows_of(records)
    by_key = {(r["scheme"], r["kernel"], r["scene"]): r for r in records}
    fig, ax = plt.subplots(figsize=(1.25 * len(scenes) + 2.2, 0.28 * len(rows) + 1.4))
    for i, (scheme, kernel) in enumerate(rows):
        for j, scene in enumerate(scenes):
            rec = by_key.get((scheme, kernel, scene))
            colour = COLOURS.get(rec["outcome"], "#eee") if rec else "#fff"
            ax.add_patch(Rectangle((j, i), 1, 1, facecolor=colour, edgecolor="#888", lw=0.5))
            if rec:
                ax.text(j + 0.5, i + 0.5, cell_text(rec), ha="center", va="center", fontsize=5.5)
    ax.set_xlim(0, len(scenes))
    ax.set_ylim(len(rows), 0)
    ax.set_xticks([j + 0.5 for j in range(len(scenes))], scenes, rotation=30, ha="right", fontsize=7)
    ax.set_yticks([i + 0.5 for i in range(len(rows))], [f"{s} / {k}" for s, k in rows], fontsize=6.5)
    ax.tick_params(length=0)
    ax.legend(handles=[Patch(facecolor=c, edgecolor="#888", label=o) for o, c in COLOURS.items()],
              loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=4, fontsize=6.5, frameon=False)
    ax.set_title("stress matrix", fontsize=9, pad=16)
    png = Path(f"{prefix}.png")
    save_figure(fig, png)
    plt.close(fig)
    return png


def matrix_table(records: list[dict[str, Any]]) -> dict[str, Any]:
    """The matrix for the report's template: scenes, and per (scheme, kernel) row one cell per
    scene (None where that run is missing) with the outcome, its colour, text and explanation."""
    scenes = scenes_of(records)
    by_key = {(r["scheme"], r["kernel"], r["scene"]): r for r in records}

    def cell(rec: dict[str, Any] | None, scene: str) -> dict[str, Any] | None:
        if rec is None:
            return None
        return {"scene": scene, "outcome": rec["outcome"], "colour": COLOURS.get(rec["outcome"], "#fff"),
                "explanation": rec.get("explanation") or "", "text": cell_text(rec)}

    return {"scenes": scenes,
            "rows": [{"scheme": scheme, "kernel": kernel,
                      "cells": [cell(by_key.get((scheme, kernel, s)), s) for s in scenes]}
                     for scheme, kernel in rows_of(records)]}


def scene_lines(records: list[dict[str, Any]]) -> list[str]:
    """One line per scene: name, title, check kind and the limits that define a wrong answer."""
    out = []
    for scene in scenes_of(records):
        rec = next(r for r in records if r["scene"] == scene)
        limits = ", ".join(f"{k[4:]} <= {v:g}" for k, v in (rec.get("limits") or {}).items())
        out.append(f"{scene}: {rec.get('title') or scene} (check {rec.get('kind', '?')}"
                   + (f"; {limits}" if limits else "") + ")")
    return out


def failure_lines(records: list[dict[str, Any]]) -> list[str]:
    """One line per run that did not simply run: label, outcome, the check's figures, then the
    measured mechanism and the published scheme's behaviour, or "not explained"."""
    return [f"{r['scene']}/{r['scheme']}/{r['kernel']}: {r['outcome']}: {r.get('explanation') or ''}"
            f" -- {stress_known.text(r.get('known'))}" for r in records if r["outcome"] != "ran"]


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--records", required=True, nargs="+", help="stress-classify records (JSON)")
    parser.add_argument("--out", required=True, help="output prefix: PREFIX.csv, PREFIX.png")
    parser.add_argument("--known", help="stress/known.yaml: the measured explanations of failing cells")


def run_cli(args: argparse.Namespace) -> int:
    records = load_stress_records(args.records, args.known)
    write_matrix_csv(f"{args.out}.csv", records)
    matrix_figure(records, args.out)
    c = counts(records)
    print("stress-matrix: " + ", ".join(f"{k} {v}" for k, v in c.items()) + f" -> {args.out}.csv/.png")
    return 0
