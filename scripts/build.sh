#!/usr/bin/env bash
# Configures and builds the engine and its tests into build/ (Release, -march=native), then
# records the engine sources' digest the build started from (build/bin/arena.sources), so the
# study pipeline plans a build only when the sources' content changed (toolbox/engine.py).
set -euo pipefail
cd "$(dirname "$0")/.."
digest=$(/usr/bin/python3 -m toolbox.engine digest)
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${ARENA_CMAKE_FLAGS:-} >/dev/null
cmake --build build -j"$(nproc)"
/usr/bin/python3 -m toolbox.engine record --binary build/bin/arena --digest "$digest"
