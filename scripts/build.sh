#!/usr/bin/env bash
# Configures and builds the engine and its tests into build/ (Release, -march=native).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${ARENA_CMAKE_FLAGS:-} >/dev/null
cmake --build build -j"$(nproc)"
