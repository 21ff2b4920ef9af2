#!/usr/bin/env bash
# Every check: the engine's formatting (clang-format 14, scripts/format.sh --check), the engine
# built with -Werror and its whole GoogleTest suite (ctest), the Python suites (ics, analysis,
# pipeline) and pyflakes over the Python packages, then the engine's suite again built with
# AddressSanitizer and UndefinedBehaviorSanitizer into build-sanitize/ (any finding fails), there
# without the tests labelled "slow" (whole runs of minutes that the Release pass has run; see
# engine/CMakeLists.txt), then the readers' libFuzzer targets for 60 s each, side by side
# (scripts/fuzz.sh, clang-14, build-fuzz/; any finding fails). ARENA_SKIP_SANITIZE=1 and
# ARENA_SKIP_FUZZ=1 skip those steps. Each step prints its wall and CPU time.
set -uo pipefail
cd "$(dirname "$0")/.."
failed=""
start=$SECONDS
step() {  # step NAME COMMAND...: a failed step fails the script after the others have run
  local name=$1 times rc
  shift
  times=$(mktemp)
  # Wall and CPU seconds: the CPU time does not depend on what else loads the machine.
  { TIMEFORMAT="%R %U %S"; time "$@" 2>&3; } 3>&2 2>"$times"
  rc=$?
  read -r wall user sys < "$times"
  rm -f "$times"
  local result=ok
  [ $rc = 0 ] || { result=FAILED; failed="$failed $name"; }
  echo "test.sh: $name $result, ${wall%.*} s wall, $(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.0f", u + s }') s CPU"
}
step format bash scripts/format.sh --check
ARENA_CMAKE_FLAGS="-DARENA_WERROR=ON ${ARENA_CMAKE_FLAGS:-}" step build bash scripts/build.sh
case "$failed" in *build*) exit 1 ;; esac  # nothing to test without a build
step ctest sh -c 'cd build && ctest -j"$(nproc)" --output-on-failure --timeout 600'
step pytest /usr/bin/python3 -m pytest -q -p no:cacheprovider ics/tests analysis/tests pipelines/tests
step pyflakes /usr/bin/python3 -m pyflakes ics analysis pipelines toolbox bench
if [ "${ARENA_SKIP_SANITIZE:-0}" != 1 ]; then
  step sanitize-build sh -c "cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARENA_SANITIZE=ON \
    -DARENA_NATIVE=OFF ${ARENA_CMAKE_FLAGS:-} >/dev/null && cmake --build build-sanitize -j$(nproc)"
  step sanitize-ctest sh -c 'cd build-sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    UBSAN_OPTIONS=print_stacktrace=1 ctest -j"$(nproc)" -LE slow --output-on-failure --timeout 900'
fi
if [ "${ARENA_SKIP_FUZZ:-0}" != 1 ]; then
  step fuzz bash scripts/fuzz.sh
fi
echo "test.sh: all steps $((SECONDS - start)) s, ${failed:+FAILED:}${failed:-passed}"
[ -z "$failed" ]
