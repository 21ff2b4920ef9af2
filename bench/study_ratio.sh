#!/usr/bin/env bash
# Benchmark (run on demand, never a test): a study's whole engine matrix (glasses and runs) with two
# engine binaries in one sitting, and their total engine seconds compared (issue 19: the default
# study's new/old ratio). Each round runs the pipeline once per binary into its own results tree;
# odd rounds run OLD first, even rounds NEW first (ABBA), so that a drift of the machine's speed
# over the sitting falls on both. Then bench/study_ratio.py prints per stage and in total the
# engine seconds of each binary, the ratio new/old, and every run whose steps differ by > 2 %.
#   OLD=/path/old/arena NEW=/path/new/arena bash bench/study_ratio.sh [configfile]
#   ROUNDS=1 (the default study takes about 45 min per binary on this machine)
#   OLD_TREE=dir: the checkout whose pipeline drives OLD (default: this one). An older engine may not
#   take the options today's pipeline passes (71dbd38 has no --overwrite): give its own commit's
#   tree, e.g. `git worktree add /tmp/old 71dbd38`, whose configfile must hold the same matrix.
# Results: <tree>/results/ratio_{old,new}_r<round>/ (removed first), logs likewise.
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
: "${OLD:?OLD=path of the reference arena binary}" "${NEW:=$top/build/bin/arena}"
ROUNDS=${ROUNDS:-1}
config=${1:-configs/study.yaml}
OLD_TREE=$(cd "${OLD_TREE:-$top}" && pwd)
run_study() {  # run_study old|new ROUND
  local which=$1 round=$2 binary name tree
  binary=$([ "$which" = old ] && echo "$OLD" || echo "$NEW")
  tree=$([ "$which" = old ] && echo "$OLD_TREE" || echo "$top")
  name="ratio_${which}_r${round}"
  cd "$tree"
  rm -rf "results/$name" "logs/$name"
  echo "== $name: $binary in $tree ($(date -u +%H:%M:%S) UTC)" >&2
  snakemake --cores "$(nproc)" --configfile "$config" --quiet \
    --config study="$name" "engine={build: false, binary: $binary, stamp: version}" >&2
}
dirs=()
for round in $(seq "$ROUNDS"); do
  order=(old new)
  [ $((round % 2)) -eq 0 ] && order=(new old)
  for which in "${order[@]}"; do
    run_study "$which" "$round"
    dirs+=("$which=$([ "$which" = old ] && echo "$OLD_TREE" || echo "$top")/results/ratio_${which}_r${round}")
  done
done
/usr/bin/python3 "$top/bench/study_ratio.py" "${dirs[@]}"
