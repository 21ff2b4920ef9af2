#!/usr/bin/env bash
# Formats the engine's C++ sources with clang-format 14 (.clang-format: Google, 120 columns).
# --check changes nothing and fails on the first file that is not formatted (scripts/test.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
format=$(command -v clang-format-14 || command -v clang-format)
mapfile -t files < <(git ls-files 'engine/*.cpp' 'engine/*.hpp')
if [ "${1:-}" = --check ]; then
  "$format" --dry-run -Werror "${files[@]}"
else
  "$format" -i "${files[@]}"
fi
