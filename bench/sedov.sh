#!/usr/bin/env bash
# Benchmark (run on demand, never a test): 32^3 Sedov-Taylor blast on a lattice IC (jittered by
# 1e-3 dx, the start of a glass; JITTER=0 for a perfect lattice), Wendland C2,
# t = 0.05, limiter on, 2 threads, for each scheme `arena list` knows (or those given as arguments).
# Prints wall seconds, steps, particle updates per second and pair interactions per second.
#   bash bench/sedov.sh [scheme ...]      N=32 THREADS=2 KERNEL=wendland-c2 by environment
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
arena="$top/build/bin/arena"
N=${N:-32}; THREADS=${THREADS:-2}; KERNEL=${KERNEL:-wendland-c2}
work=${WORK:-$(mktemp -d /tmp/arena-bench-XXXX)}
schemes=("$@")
if [ ${#schemes[@]} -eq 0 ]; then
  mapfile -t schemes < <("$arena" list | awk '/^schemes:/{s=1;next} /^kernels:/{s=0} s{print $1}')
fi
cd "$top"
/usr/bin/python3 -m ics grid --n "$N" --jitter "${JITTER:-1e-3}" --out-ic "$work/grid.hdf5" >/dev/null
printf '%-12s %8s %6s %14s %16s %16s %16s\n' scheme wall_s steps updates/s pairs/s density_pairs/s force_pairs/s
for scheme in "${schemes[@]}"; do
  /usr/bin/python3 -m ics sedov --glass "$work/grid.hdf5" --n "$N" --scheme "$scheme" --kernel "$KERNEL" \
    --out-ic "$work/sedov_$scheme.hdf5" --out-params "$work/sedov_$scheme.yml" --output-dir "out_$scheme" >/dev/null
  "$arena" run "$work/sedov_$scheme.yml" --threads "$THREADS" --quiet
  /usr/bin/python3 - "$work/out_$scheme/run_summary.json" "$scheme" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); p = s["phases"]
rate = lambda n, t: n / t if t > 0 else float("nan")
print(f"{sys.argv[2]:<12} {s['wall_seconds']:8.2f} {s['steps']:6d} {rate(s['particle_updates'], s['wall_seconds']):14.3e} "
      f"{rate(s['pair_interactions'], s['wall_seconds']):16.3e} {rate(s['density_pairs'], p.get('density', 0)):16.3e} "
      f"{rate(s['force_pairs'], p.get('force', 0)):16.3e}")
print("             phases: " + ", ".join(f"{k} {v:.2f} s" for k, v in sorted(p.items())))
PY
done
echo "(work files in $work; loop rates are per wall second on $THREADS threads)"
