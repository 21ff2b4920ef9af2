"""Breakdown of a study's engine time by scheme and test (run on demand; not a test).

    /usr/bin/python3 bench/study_time.py [results/study]

Reads every run_summary.json under runs/ and glass/ (wall seconds, steps, threads) and the
Snakemake benchmark files (CPU seconds of each job), and prints Markdown tables: per run, and
summed per scheme x stage. Used for bench/study_time.md.
"""

from __future__ import annotations

import csv
import json
import sys
from collections import defaultdict
from pathlib import Path


def _bench_cpu(bench: Path) -> float | None:
    if not bench.exists():
        return None
    rows = list(csv.DictReader(bench.open(), delimiter="\t"))
    try:
        return float(rows[-1]["cpu_time"])
    except (KeyError, ValueError, IndexError):
        return None


def collect(results: Path) -> list[dict]:
    rows = []
    for summary in sorted(results.glob("runs/*/*/*/n*/*/run_summary.json")):
        test, scheme, kernel, n, variant = summary.parts[-6:-1]
        s = json.loads(summary.read_text())
        bench = results / "benchmarks" / "runs" / test / scheme / kernel / n / f"{variant}.tsv"
        rows.append(dict(stage=test, scheme=scheme, kernel=kernel, n=int(n[1:]), variant=variant,
                         status=s.get("status"), wall=s.get("wall_seconds") or 0.0,
                         steps=s.get("steps"), threads=s.get("threads"), cpu=_bench_cpu(bench)))
    for summary in sorted(results.glob("glass/*/*/n*/run_summary.json")):
        scheme, kernel, n = summary.parts[-4:-1]
        s = json.loads(summary.read_text())
        bench = results / "benchmarks" / "glass" / scheme / kernel / f"{n}.tsv"
        rows.append(dict(stage="glass", scheme=scheme, kernel=kernel, n=int(n[1:]), variant="base",
                         status=s.get("status"), wall=s.get("wall_seconds") or 0.0,
                         steps=s.get("steps"), threads=s.get("threads"), cpu=_bench_cpu(bench)))
    return rows


def main(argv: list[str]) -> int:
    results = Path(argv[1] if len(argv) > 1 else "results/study")
    rows = collect(results)
    print("| stage | scheme | N | status | wall (s) | CPU (s) | steps | threads |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        cpu = f"{r['cpu']:.1f}" if r["cpu"] is not None else ""
        print(f"| {r['stage']} | {r['scheme']} | {r['n']} | {r['status']} | {r['wall']:.1f} | {cpu} "
              f"| {r['steps']} | {r['threads']} |")
    table: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    stages = []
    for r in rows:
        table[r["scheme"]][r["stage"]] += r["wall"]
        if r["stage"] not in stages:
            stages.append(r["stage"])
    print()
    print("| scheme | " + " | ".join(stages) + " | total |")
    print("|---|" + "---|" * (len(stages) + 1))
    for scheme, per in table.items():
        print(f"| {scheme} | " + " | ".join(f"{per.get(s, 0.0):.0f}" for s in stages)
              + f" | {sum(per.values()):.0f} |")
    print(f"\nengine wall seconds, all rows: {sum(r['wall'] for r in rows):.0f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
