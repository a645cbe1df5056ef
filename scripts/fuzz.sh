#!/bin/sh
# Build the libFuzzer harnesses of fuzz/ with clang (ASan + UBSan, LeakSanitizer
# on) into build-fuzz/ and run each for SECONDS (default 20) on a temporary copy
# of its seed corpus and regression inputs, so the repository corpus never
# grows.  Fails if any harness finds a crash, a leak, undefined behaviour, a
# broken contract or a timeout; the input is kept in build-fuzz/artifacts/.
#
#   scripts/fuzz.sh [SECONDS [HARNESS...]]
#   FUZZ_JOBS=N      run N fuzzing jobs per harness in parallel (-jobs/-workers)
#   FUZZ_KEEP=DIR    keep the grown corpora in DIR/NAME (default: deleted)
#   FUZZ_ARGS='...'  more libFuzzer flags, e.g. '-only_ascii=1'
#   SOMAC_FUZZ_STRICT=0  skip the issue-8 contract checks (on by default); or a
#                    list of groups to keep: finite,message,ids,range (fuzz/fuzz.h)
set -eu
cd "$(dirname "$0")/.."
root=$(pwd)
secs=${1:-20}
[ $# -gt 0 ] && shift
harnesses=${*:-quantity design_load design_set axis csv measure pixels cameras catalog}
jobs=${FUZZ_JOBS:-1}
scripts/setup.sh

echo "== build the libFuzzer harnesses (clang) in build-fuzz" >&2
cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DSOMAC_FUZZ=ON -DSOMAC_TESTS=OFF >/dev/null
targets=""
for h in $harnesses; do targets="$targets --target fuzz_$h"; done
# shellcheck disable=SC2086
cmake --build build-fuzz -j "$(nproc 2>/dev/null || echo 2)" $targets >/dev/null

work=$(mktemp -d "${TMPDIR:-/tmp}/somac-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
trap 'exit 130' INT TERM
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=""
summary=""
for h in $harnesses; do
    case $h in
        quantity|design_set|axis) maxlen=256 ;;
        *) maxlen=8192 ;;  # past the readers' 4096-byte line limit
    esac
    corpus="$work/corpus-$h"
    mkdir -p "$corpus" "build-fuzz/artifacts/$h"
    for f in "fuzz/corpus/$h"/* "fuzz/regressions/$h"/*; do
        [ -f "$f" ] && cp "$f" "$corpus/"
    done
    log="build-fuzz/artifacts/$h/last.log"
    par=""
    [ "$jobs" -gt 1 ] && par="-jobs=$jobs -workers=$jobs"
    echo "== fuzz $h for ${secs} s (-max_len=$maxlen${par:+ $par})" >&2
    rc=0
    # shellcheck disable=SC2086
    (cd "build-fuzz/artifacts/$h" &&
     "$root/build-fuzz/fuzz/fuzz_$h" -max_total_time="$secs" -max_len="$maxlen" \
         -dict="$root/fuzz/somac.dict" -timeout=10 -rss_limit_mb=2048 \
         -print_final_stats=1 -artifact_prefix="$root/build-fuzz/artifacts/$h/" \
         $par ${FUZZ_ARGS:-} "$corpus") >"$log" 2>&1 || rc=$?
    # with -jobs the workers write fuzz-N.log beside the artifacts
    execs=$(cat "$log" "build-fuzz/artifacts/$h"/fuzz-*.log 2>/dev/null |
            sed -n 's/^stat::number_of_executed_units: *//p' | awk '{s += $1} END {print s + 0}')
    summary="$summary$(printf '%-12s %12s executions  exit %s' "$h" "$execs" "$rc")
"
    if [ "$rc" != 0 ]; then
        failed="$failed $h"
        echo "fuzz: $h FAILED (exit $rc); log $log; input(s):" >&2
        ls "build-fuzz/artifacts/$h" | grep -E '^(crash|leak|timeout|oom|slow-unit)-' >&2 || true
        grep -E 'ERROR|SUMMARY|runtime error|contract broken' "$log" | head -5 >&2 || true
    fi
    if [ -n "${FUZZ_KEEP:-}" ]; then
        mkdir -p "$FUZZ_KEEP/$h" && cp "$corpus"/* "$FUZZ_KEEP/$h/" 2>/dev/null || true
    fi
    rm -rf "$corpus"
done
printf '%s' "$summary" >&2
if [ -n "$failed" ]; then
    echo "fuzz: FAILED:$failed (add each input to fuzz/regressions/NAME/ once fixed)" >&2
    exit 1
fi
echo "fuzz: all harnesses ran ${secs} s without a finding" >&2
