#!/usr/bin/env bash
# Benchmark (run on demand, never a test): the arena side of issue 19's table, one run per row, on
# the arena's own lattice ICs (jittered by 1e-3 dx) at the table's N, Wendland C2, 2 threads.
# Prints per row: wall seconds, CPU seconds (user + system: what a loaded machine changes least),
# steps, tree rebuilds, particle updates per wall second, peak RSS per particle and the row's L1
# (analysis score: Sedov density, Sod/Gresho as in the study).
#   bash bench/rows.sh [row ...]        rows: sedov32-du sedov32-apu sedov32-mfm sedov64-du
#                                              sod16-du sod16-apu gresho32-du gresho32-apu (and -mfm, -mfv of any test)
#   ARENA=path/to/arena   binary to time (default build/bin/arena); THREADS=2
#   WORK=dir              keeps the ICs (made once, reused: old/new binaries see the same files)
#   T_SCALE=0.2           shortens every row's end time (profiling); L1 is then not the table's
#   WRAP="valgrind --tool=callgrind --callgrind-out-file=..."  prefix of the engine command
#   ARGS="--set TimeIntegration.lazy_drift=false"  extra arguments of the engine command
# Old/new comparisons: run the rows alternately with two ARENA binaries on the same WORK
# (bench/compare.sh does it, three rounds, medians).
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
arena=${ARENA:-$top/build/bin/arena}
THREADS=${THREADS:-2}; T_SCALE=${T_SCALE:-1}; WRAP=${WRAP:-}; ARGS=${ARGS:-}
work=${WORK:-$(mktemp -d /tmp/arena-rows-XXXX)}
mkdir -p "$work"
PY=/usr/bin/python3
rows=("$@")
[ ${#rows[@]} -eq 0 ] && rows=(sedov32-du sedov32-apu sedov32-mfm sedov64-du sod16-du sod16-apu gresho32-du gresho32-apu)
cd "$top"

grid() {  # grid N -> path of a jittered lattice, made once
  local f="$work/grid_$1.hdf5"
  [ -f "$f" ] || $PY -m ics grid --n "$1" --jitter 1e-3 --out-ic "$f" >/dev/null
  echo "$f"
}

# ic ROW -> writes $work/ROW.yml (and its IC) once; echoes "test n"
ic() {
  local row=$1 test=${1%%[0-9]*} rest=${1#*[a-z]} n scheme
  n=${row//[^0-9-]/}; n=${n%%-*}
  case ${row##*-} in du) scheme=du ;; apu) scheme=anarchy-pu ;; mfm) scheme=gizmo-mfm ;; mfv) scheme=gizmo-mfv ;; *) echo "unknown row $row" >&2; exit 1 ;; esac
  local yml="$work/$row.yml"
  if [ ! -f "$yml" ]; then
    case $test in
      sedov) $PY -m ics sedov --glass "$(grid "$n")" --n "$n" --scheme "$scheme" --kernel wendland-c2 \
               --out-ic "$work/$row.hdf5" --out-params "$yml" --output-dir "out_$row" >/dev/null ;;
      sod) $PY -m ics sod --glass-high "$(grid $((2 * n)))" --glass-low "$(grid "$n")" --n "$n" --scheme "$scheme" \
               --kernel wendland-c2 --out-ic "$work/$row.hdf5" --out-params "$yml" --output-dir "out_$row" >/dev/null ;;
      gresho) $PY -m ics gresho --glass "$(grid "$n")" --n "$n" --scheme "$scheme" --kernel wendland-c2 \
               --out-ic "$work/$row.hdf5" --out-params "$yml" --output-dir "out_$row" >/dev/null ;;
      *) echo "unknown row $row" >&2; exit 1 ;;
    esac
  fi
  echo "$test $n"
}

printf '%-13s %8s %8s %6s %5s %12s %9s %10s\n' row wall_s cpu_s steps trees updates/s B/part L1
for row in "${rows[@]}"; do
  read -r test n < <(ic "$row")
  yml="$work/$row.yml"
  if [ "$T_SCALE" != 1 ]; then  # a shortened copy of the parameter file
    $PY - "$yml" "$T_SCALE" "$work/${row}_short.yml" <<'PY'
import sys, yaml
p = yaml.safe_load(open(sys.argv[1])); t = p["TimeIntegration"]["time_end"] * float(sys.argv[2])
p["TimeIntegration"]["time_end"] = t
p["Snapshots"]["output_list"] = [x for x in p["Snapshots"].get("output_list", []) if x < t]
yaml.safe_dump(p, open(sys.argv[3], "w"))
PY
    yml="$work/${row}_short.yml"
  fi
  rm -rf "$work/out_$row"
  /usr/bin/time -f "%U %S" -o "$work/cpu_$row" $WRAP "$arena" run "$yml" --threads "$THREADS" --quiet $ARGS
  out="$work/out_$row"
  snap=$(ls "$out"/*_0*.hdf5 | sort | tail -1)
  $PY -m analysis score --test "$test" --snapshot "$snap" --summary "$out/run_summary.json" --out "$out/score.json" >/dev/null 2>&1 || true
  $PY - "$out" "$row" "$work/cpu_$row" <<'PY'
import json, os, sys
out, row, cpu_file = sys.argv[1:]
cpu = sum(float(x) for x in open(cpu_file).read().split()[-2:])
s = json.load(open(f"{out}/run_summary.json"))
l1 = "-"
if os.path.exists(f"{out}/score.json"):  # every region's L1 (the first is the table's)
    l1 = " ".join(f"{k}={v:.4g}" for k, v in json.load(open(f"{out}/score.json"))["l1"].items())
rss = s["peak_memory_mb"] * 1024 * 1024  # ru_maxrss
n = s["num_particles"]
print(f"{row:<13} {s['wall_seconds']:8.2f} {cpu:8.2f} {s['steps']:6d} {s.get('tree_rebuilds', 0):5d} "
      f"{s['particle_updates'] / s['wall_seconds']:12.3e} {rss / n:9.0f} {l1}")
PY
done
echo "(work files in $work)"
