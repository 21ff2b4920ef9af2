#!/usr/bin/env bash
# Old/new engine comparison (run on demand, never a test): each row of bench/rows.sh is run with
# the OLD and the NEW binary alternately, ROUNDS times (default 3), on the same IC files, both at
# the same niceness; prints every run, then per row the median walls, their ratio new/old, and
# whether steps and L1 agree.
#   OLD=/path/old/arena NEW=/path/new/arena bash bench/compare.sh [row ...]
#   WORK=dir (ICs reused), ROUNDS=3, T_SCALE=1, THREADS=2 as in bench/rows.sh; METRIC=wall (or cpu:
#   user + system seconds, for a machine too loaded for walls to mean anything)
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
: "${OLD:?OLD=path of the reference arena binary}" "${NEW:=$top/build/bin/arena}"
ROUNDS=${ROUNDS:-3}
export WORK=${WORK:-$(mktemp -d /tmp/arena-compare-XXXX)} T_SCALE=${T_SCALE:-1} THREADS=${THREADS:-2}
rows=("$@")
[ ${#rows[@]} -eq 0 ] && rows=(sedov32-du sedov32-apu sedov32-mfm sedov64-du sod16-du sod16-apu gresho32-du gresho32-apu)
log="$WORK/compare.log"
: >"$log"
for row in "${rows[@]}"; do
  for r in $(seq "$ROUNDS"); do
    for which in old new; do
      bin=$OLD; [ $which = new ] && bin=$NEW
      ARENA=$bin bash "$top/bench/rows.sh" "$row" | awk -v w=$which -v r="$r" 'NR == 2 {print w, r, $0}' | tee -a "$log"
    done
  done
done
/usr/bin/python3 - "$log" <<'PY'
import os, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    which, rnd, row, wall, cpu, steps, trees, ups, bpp, *l1 = line.split()
    t = float(cpu if os.environ.get("METRIC", "wall") == "cpu" else wall)
    runs.setdefault(row, {}).setdefault(which, []).append((t, int(steps), float(bpp), " ".join(l1)))
print(f"{os.environ.get('METRIC', 'wall')} seconds, medians of {len(next(iter(runs.values()))['old'])} rounds")
print(f"{'row':<13} {'old_s':>8} {'new_s':>8} {'new/old':>8} {'steps o/n':>11} {'B/part o/n':>12}  L1 same")
for row, d in runs.items():
    o, n = d["old"], d["new"]
    mo, mn = statistics.median(r[0] for r in o), statistics.median(r[0] for r in n)
    print(f"{row:<13} {mo:8.2f} {mn:8.2f} {mn / mo:8.3f} {o[0][1]:>5}/{n[0][1]:<5} {o[0][2]:>5.0f}/{n[0][2]:<6.0f}  "
          f"{'yes' if o[0][3] == n[0][3] else 'NO: ' + o[0][3] + ' | ' + n[0][3]}")
PY
