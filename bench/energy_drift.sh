#!/usr/bin/env bash
# Benchmark (run on demand, never a test): relative total-energy drift of the 32^3 Sedov blast
# (jittered lattice, `ics grid --jitter 1e-3`, then `ics sedov`, t = 0.05, the default kernel,
# limiter on, 1 thread) for each scheme given (default: all six). The drift is
# E_tot(last statistics.txt row) / E_tot(first row) - 1, where every particle is synchronised;
# "largest" is the largest |E_tot / E_tot(0) - 1| of any row. Extra `--set` overrides go in SET.
#   bash bench/energy_drift.sh [scheme ...]      N=32 by environment; SET="SPH.CFL_condition=0.05"
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
arena=${ARENA:-$top/build/bin/arena}
N=${N:-32}
work=${WORK:-$(mktemp -d /tmp/arena-drift-XXXX)}
schemes=("$@")
[ ${#schemes[@]} -eq 0 ] && schemes=(du da pu anarchy-pu gizmo-mfm gizmo-mfv)
sets=()
for s in ${SET:-}; do sets+=(--set "$s"); done
cd "$top"
/usr/bin/python3 -m ics grid --n "$N" --jitter 1e-3 --out-ic "$work/grid.hdf5" >/dev/null
printf '%-12s %6s %10s %10s\n' scheme steps drift largest
for scheme in "${schemes[@]}"; do
  /usr/bin/python3 -m ics sedov --glass "$work/grid.hdf5" --n "$N" --scheme "$scheme" \
    --out-ic "$work/sedov_$scheme.hdf5" --out-params "$work/sedov_$scheme.yml" --output-dir "out_$scheme" >/dev/null
  "$arena" run "$work/sedov_$scheme.yml" --threads 1 --quiet --overwrite "${sets[@]}"
  /usr/bin/python3 - "$work/out_$scheme" "$scheme" <<'PY'
import json, sys
out, scheme = sys.argv[1:]
E = [float(line.split()[7]) for line in open(out + "/statistics.txt") if not line.startswith("#")]
s = json.load(open(out + "/run_summary.json"))
largest = max(abs(e / E[0] - 1) for e in E)
print(f"{scheme:<12} {s['steps']:6d} {100 * (E[-1] / E[0] - 1):+9.3f}% {100 * largest:9.3f}%  ({s['status']}, t = {s['time_reached']:g}, {s['git_commit']})")
PY
done
echo "(work files in $work)"
