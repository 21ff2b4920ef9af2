#!/usr/bin/env bash
# Every test: the engine's GoogleTest suite (ctest) and the Python suites (ics, analysis, pipeline).
set -uo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh || exit 1
status=0
(cd build && ctest -j"$(nproc)" --output-on-failure --timeout 600) || status=1
/usr/bin/python3 -m pytest -q -p no:cacheprovider ics/tests analysis/tests $( [ -d pipelines/tests ] && echo pipelines/tests ) || status=1
exit $status
