#!/usr/bin/env bash
# Tiled vs faithful glasses at N = 32 (bench/tiled_glass.md): the quality of a 32^3 glass and the
# Sedov and Gresho L1 of runs started from it.
#
#   bash bench/tiled_glass.sh NAME GLASS [OUT_DIR] [TESTS...]
#     NAME: label (faithful32, tiled16, ...); GLASS: a 32^3 glass file; OUT_DIR: results/tiling
#     TESTS: test:scheme pairs (default sedov:du sedov:gizmo-mfm gresho:du gresho:pu)
# One thread per run, under nice; ARENA selects the binary (build/bin/arena).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
name=$1 glass=$2 out=${3:-results/tiling}/$1
shift $(( $# < 3 ? $# : 3 ))
specs=("$@"); [ ${#specs[@]} -gt 0 ] || specs=(sedov:du sedov:gizmo-mfm gresho:du gresho:pu)
ARENA=${ARENA:-$ROOT/build/bin/arena}
py() { PYTHONPATH="$ROOT" nice -n 10 /usr/bin/python3 "$@"; }
sets() {  # the scheme's fixed parameters as --set options (as pipelines/common.smk scheme_sets)
  py - "$ROOT/configs/schemes/$1.yaml" <<'PYEOF'
import sys, yaml
def flat(prefix, node):
    for k, v in node.items():
        name = f"{prefix}.{k}" if prefix else str(k)
        yield from flat(name, v) if isinstance(v, dict) else [(name, v)]
for k, v in flat("", yaml.safe_load(open(sys.argv[1])) or {}):
    print(f"--set {k}={'true' if v is True else 'false' if v is False else v}", end=" ")
PYEOF
}
mkdir -p "$out"
py -m ics glass-quality --glass "$glass" --kernel wendland-c2 > "$out/quality.json"
for spec in "${specs[@]}"; do
  test=${spec%%:*} scheme=${spec#*:}
  # The pipeline's layout, so that `pipelines/cost_model.py calibrate OUT_DIR/NAME` reads the runs.
  ic=$out/ics/$test/$scheme/wendland-c2/n32 run=$out/runs/$test/$scheme/wendland-c2/n32/base
  score=$out/scores/$test/$scheme/wendland-c2/n32/base.json
  mkdir -p "$ic" "$run" "$(dirname "$score")"
  py -m ics "$test" --glass "$glass" --n 32 --scheme "$scheme" --kernel wendland-c2 --eta 1.2348 \
     --out-ic "$ic/ic.hdf5" --out-params "$ic/params.yml" > "$ic/ic.log" 2>&1
  # shellcheck disable=SC2046
  py "$ROOT/pipelines/tools.py" run-engine --arena "$ARENA" --params "$ic/params.yml" --threads 1 \
     --out-dir "$run" $(sets "$scheme") > "$run.log" 2>&1
  py "$ROOT/pipelines/tools.py" score --test "$test" --summary "$run/run_summary.json" --n 32 \
     --scheme "$scheme" --kernel wendland-c2 --variant base --label "$name/$test/$scheme" \
     --sod-variant exact --gresho-radius cylindrical --out "$score" > "$score.log" 2>&1
  echo "$name $spec: $(py -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['status'], r['l1'])" "$score")"
done
