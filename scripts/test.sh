#!/bin/sh
# Set up, build with -Werror and run the whole test suite; then build again
# with AddressSanitizer + UndefinedBehaviorSanitizer (LeakSanitizer on) and
# run the whole suite again.  Usage: scripts/test.sh
set -eu
cd "$(dirname "$0")/.."
scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)

echo "== build (-Werror) and test" >&2
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSOMAC_WERROR=ON >/dev/null
cmake --build build -j "$jobs" >/dev/null
(cd build && ctest --output-on-failure -j "$jobs")

echo "== build with ASan + UBSan and test" >&2
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DSOMAC_WERROR=ON -DSOMAC_SANITIZE=ON >/dev/null
cmake --build build-asan -j "$jobs" >/dev/null
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    sh -c 'cd build-asan && ctest --output-on-failure -j "$0"' "$jobs"

echo "== fuzz smoke (libFuzzer, 15 s per harness)" >&2
scripts/fuzz.sh 15
