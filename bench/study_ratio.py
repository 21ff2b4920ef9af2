"""Engine seconds of one study's matrix under two binaries (bench/study_ratio.sh; not a test).

    /usr/bin/python3 bench/study_ratio.py old=results/ratio_old_r1 new=results/ratio_new_r1 [...]

Each run's engine wall seconds (run_summary.json, glasses included) is the median over the rounds
given for its binary; prints per stage the totals of old and new and their ratio, the total ratio,
runs that did not end "ok", and runs whose step counts differ by more than 2 % (a speed-up that
changes the steps is not one).
"""

from __future__ import annotations

import statistics
import sys
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from study_time import collect  # noqa: E402


def _runs(dirs: list[Path]) -> dict[tuple, dict]:
    """Per run key, the median wall over the rounds and the first round's steps and status."""
    walls: dict[tuple, list[float]] = defaultdict(list)
    first: dict[tuple, dict] = {}
    for d in dirs:
        for r in collect(d):
            key = (r["stage"], r["scheme"], r["kernel"], r["n"], r["variant"])
            walls[key].append(r["wall"])
            first.setdefault(key, r)
    return {k: dict(first[k], wall=statistics.median(w)) for k, w in walls.items()}


def main(argv: list[str]) -> int:
    dirs: dict[str, list[Path]] = defaultdict(list)
    for arg in argv[1:]:
        which, _, path = arg.partition("=")
        if which not in ("old", "new") or not path or not Path(path).is_dir():
            print(f"study_ratio: expected old=DIR or new=DIR (an existing results tree), not '{arg}'",
                  file=sys.stderr)
            return 1
        dirs[which].append(Path(path))
    if not dirs["old"] or not dirs["new"]:
        print("study_ratio: give at least one old=DIR and one new=DIR", file=sys.stderr)
        return 1
    old, new = _runs(dirs["old"]), _runs(dirs["new"])
    keys = sorted(set(old) | set(new))
    stages = sorted({k[0] for k in keys})
    print("| stage | old engine s | new engine s | new/old |")
    print("|---|---|---|---|")
    for stage in stages:
        o = sum(old[k]["wall"] for k in keys if k[0] == stage and k in old)
        n = sum(new[k]["wall"] for k in keys if k[0] == stage and k in new)
        print(f"| {stage} | {o:.1f} | {n:.1f} | {n / o:.3f} |" if o > 0 else f"| {stage} | {o:.1f} | {n:.1f} | - |")
    total_old = sum(r["wall"] for r in old.values())
    total_new = sum(r["wall"] for r in new.values())
    print(f"\ntotal engine seconds: old {total_old:.1f}, new {total_new:.1f}, "
          f"new/old {total_new / total_old:.3f}" if total_old > 0 else "\nno engine seconds in the old tree")
    for k in keys:
        name = "/".join(map(str, k))
        if k not in old or k not in new:
            print(f"only in {'new' if k not in old else 'old'}: {name}")
            continue
        for which, r in (("old", old[k]), ("new", new[k])):
            if r["status"] != "ok":
                print(f"{which} {name}: status {r['status']}")
        so, sn = old[k]["steps"] or 0, new[k]["steps"] or 0
        if so and abs(sn - so) > 0.02 * so:
            print(f"steps differ by more than 2 %: {name} old {so} new {sn}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
