#!/usr/bin/env bash
# Benchmark (run on demand, never a test): the Evrard collapse with self-gravity, 32^3-equivalent
# particles (N=32), t = 0.8, 2 threads; prints wall seconds, steps, the share of gravity and the
# total-energy drift, then the pressure L1 against the 1D reference. Scheme by argument (default anarchy-pu, the mature code's 381 s reference).
#   bash bench/evrard.sh [scheme]         N=32 THREADS=2 by environment
#   ARENA=path/to/arena  binary to run (default build/bin/arena), for old/new comparisons
#   T_END=0.2            stop earlier than t = 0.8 (the L1 is then skipped: the reference is at 0.8)
#   REF=path             the 1D reference (default results/reference/evrard_16000.txt)
# Every scheme, one after the other: for s in du da pu anarchy-pu gizmo-mfm gizmo-mfv; do bash bench/evrard.sh $s; done
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
scheme=${1:-anarchy-pu}; N=${N:-32}; THREADS=${THREADS:-2}
arena=${ARENA:-$top/build/bin/arena}; t_end=${T_END:-0.8}
work=${WORK:-$(mktemp -d /tmp/arena-evrard-XXXX)}
cd "$top"
/usr/bin/python3 -m ics evrard --n "$N" --scheme "$scheme" --out-ic "$work/evrard.hdf5" \
  --out-params "$work/evrard.yml" --output-dir out >/dev/null
if [ "$t_end" != 0.8 ]; then
  # the snapshot times past t_end are dropped (the engine writes the final state anyway)
  /usr/bin/python3 - "$work/evrard.yml" "$t_end" <<'PY'
import re, sys
path, t = sys.argv[1], float(sys.argv[2])
text = open(path).read().replace("time_end: 0.8", f"time_end: {t}")
keep = lambda m: "output_list: [" + ", ".join(v for v in m.group(1).split(",") if float(v) < t) + "]"
open(path, "w").write(re.sub(r"output_list: \[(.*)\]", keep, text))
PY
fi
rm -rf "$work/out"
"$arena" run "$work/evrard.yml" --threads "$THREADS" --quiet
/usr/bin/python3 - "$work/out" <<'PY'
import json, sys
import numpy as np
out = sys.argv[1]
s = json.load(open(f"{out}/run_summary.json"))
stats = np.loadtxt(f"{out}/statistics.txt")
e0, e1 = stats[0, 7], stats[-1, 7]
g = s["phases"].get("gravity", 0.0)
print(f"{s['scheme']}: wall {s['wall_seconds']:.1f} s, {s['steps']} steps, {s['particle_updates']} updates, "
      f"gravity {g:.1f} s ({100 * g / s['wall_seconds']:.0f} %), E_tot {e0:.6f} -> {e1:.6f} "
      f"(drift {abs(e1 - e0) / abs(e0):.1e})")
print("phases: " + ", ".join(f"{k} {v:.1f} s" for k, v in sorted(s["phases"].items())))
PY
# Pressure L1 over 0.05 < r < 0.9 against the 1D reference (the study's score), if it exists.
ref=${REF:-$top/results/reference/evrard_16000.txt}
if [ "$t_end" != 0.8 ]; then
  echo "(t_end $t_end: no L1)"
elif [ -f "$ref" ]; then
  snap=$(ls "$work"/out/*_0*.hdf5 | sort | tail -1)
  /usr/bin/python3 -m analysis score --test evrard --snapshot "$snap" --summary "$work/out/run_summary.json" \
    --reference "$ref" --out "$work/score.json"
else
  echo "(no $ref: make it with /usr/bin/python3 -m analysis evrard-reference --shells 16000 --out $ref)"
fi
echo "(work files in $work)"
