#!/usr/bin/env bash
# Two-thread twins of some one-thread calibration runs (bench/cost_model.md, "parallel"): the same
# ICs and parameters as CALIB/runs/..., on THREADS threads, one run at a time, into OUT in the
# pipeline's layout. `pipelines/cost_model.py calibrate ... --thread-pairs OUT` fits the machine's
# two-thread factor from them: one-thread CPU seconds / (THREADS x two-thread wall).
#
#   bash bench/thread_pairs.sh CALIB OUT [THREADS] [test/scheme/kernel/nN ...]
# Default runs: two per stage family, SPH and GIZMO, at the largest calibrated N.
set -euo pipefail
calib=$1 out=$2 threads=${3:-2}
shift $(( $# < 3 ? $# : 3 ))
runs=("$@")
[ ${#runs[@]} -gt 0 ] || runs=(sedov/gizmo-mfm/wendland-c2/n32 sedov/pu/wendland-c2/n32 gresho/gizmo-mfm/wendland-c2/n16
                                evrard/du/wendland-c2/n16 sod/gizmo-mfv/wendland-c2/n8)
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
logs=logs/$(basename "$calib")  # run from the study's working directory (results/ and logs/)
for r in "${runs[@]}"; do
  # The calibration run's own command (pipelines/tools.py run-engine logs it), at THREADS threads.
  cmd=$(grep -h "^run-engine: " "$logs/runs/$r/base.log" | head -1 | sed 's/^run-engine: //')
  [ -n "$cmd" ] || { echo "thread_pairs: no run-engine line in $logs/runs/$r/base.log" >&2; exit 1; }
  dir=$out/runs/$r/base
  mkdir -p "$dir"
  # shellcheck disable=SC2086
  set -- $cmd
  binary=$1 params=$3
  shift 3
  args=()
  while [ $# -gt 0 ]; do
    case $1 in
      --threads) shift ;;
      --set) if [[ $2 == Snapshots.output_dir=* ]]; then :; else args+=(--set "$2"); fi; shift ;;
      --overwrite) ;;
      *) args+=("$1") ;;
    esac
    shift
  done
  PYTHONPATH="$ROOT" /usr/bin/python3 -m pipelines.tools run-engine --arena "$binary" --params "$params" \
    --threads "$threads" --out-dir "$dir" "${args[@]}" > "$dir.log" 2>&1
  echo "$r: $(/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['threads'], 'threads', s['wall_seconds'], 's')" "$dir/run_summary.json")"
done
