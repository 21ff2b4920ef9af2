#!/usr/bin/env bash
# Every check: the engine's formatting (clang-format 14, scripts/format.sh --check), the engine
# built with -Werror and its whole GoogleTest suite (ctest), the Python suites (ics, analysis,
# pipeline) and pyflakes over the Python packages, then the engine's suite again built with
# AddressSanitizer and UndefinedBehaviorSanitizer into build-sanitize/ (any finding fails), there
# without the tests labelled "slow" (whole runs of minutes that the Release pass has run; see
# engine/CMakeLists.txt), then the readers' libFuzzer targets for 60 s each (scripts/fuzz.sh,
# clang-14, build-fuzz/; any finding fails). ARENA_SKIP_SANITIZE=1 and ARENA_SKIP_FUZZ=1 skip
# those steps.
set -uo pipefail
cd "$(dirname "$0")/.."
status=0
bash scripts/format.sh --check || status=1
ARENA_CMAKE_FLAGS="-DARENA_WERROR=ON ${ARENA_CMAKE_FLAGS:-}" bash scripts/build.sh || exit 1
(cd build && ctest -j"$(nproc)" --output-on-failure --timeout 600) || status=1
/usr/bin/python3 -m pytest -q -p no:cacheprovider ics/tests analysis/tests $( [ -d pipelines/tests ] && echo pipelines/tests ) || status=1
/usr/bin/python3 -m pyflakes ics analysis pipelines toolbox bench || status=1  # Python checker (Debian's pyflakes)
if [ "${ARENA_SKIP_SANITIZE:-0}" != 1 ]; then
  cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DARENA_SANITIZE=ON -DARENA_NATIVE=OFF \
    ${ARENA_CMAKE_FLAGS:-} >/dev/null &&
    cmake --build build-sanitize -j"$(nproc)" &&
    (cd build-sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      ctest -j"$(nproc)" -LE slow --output-on-failure --timeout 900) || status=1
fi
if [ "${ARENA_SKIP_FUZZ:-0}" != 1 ]; then
  bash scripts/fuzz.sh || status=1
fi
exit $status
