#!/usr/bin/env bash
# The cost plan of a study before it runs: per stage (glasses, each test, scans, Python jobs) and in
# all, the predicted core-hours, the wall time on this machine and on K nodes x C cores.
# Runs nothing heavy: reads the config and the cost model's calibration (pipelines/cost_model.py).
#
#   bash scripts/plan.sh --configfile configs/full.yaml [--nodes 4 --cores-per-node 64]
#                        [--local-cores 2] [--glass both|config|faithful|tiled] [--json]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHONPATH="$ROOT${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 -m pipelines.cost_model plan "$@"
