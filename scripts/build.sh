#!/usr/bin/env bash
# Configures and builds the engine and its tests into build/ (Release, -march=native).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${ARENA_CMAKE_FLAGS:-} >/dev/null
cmake --build build -j"$(nproc)"
# Newer than every engine source, even one no target compiles, so that Snakemake's build rule is
# not planned right after this script (it would rebuild nothing, and the runs of that invocation
# would not see the new engine; see pipelines/common.smk).
touch build/bin/arena
