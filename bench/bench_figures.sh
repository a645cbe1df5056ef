#!/bin/sh
# 'somac reproduce --out DIR' as a whole process, with and without figures:
# the median wall time of RUNS runs (default 11) per binary, and the median
# CPU time (user + system, gnuplot included) when /usr/bin/time is there.
# With a second binary (e.g. main's) both are run in turn, run by run, so
# that a change in the machine's load falls on both alike (issue 15: full
# reproduce with figures at most 120 ms).
# Usage: bench_figures.sh SOMAC [BASELINE_SOMAC] [RUNS]
set -u
new=$1
old=${2:-}
runs=${3:-11}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
have_time=0
[ -x /usr/bin/time ] && have_time=1

# one run of "$@" into a fresh directory: "wall_ms cpu_ms" (cpu "-" unknown)
one() {
    rm -rf "$tmp/out"
    s=$(date +%s%N)
    if [ $have_time = 1 ]; then
        /usr/bin/time -f '%U %S' -o "$tmp/cpu" "$@" --out "$tmp/out" >/dev/null 2>&1 || return 1
    else
        "$@" --out "$tmp/out" >/dev/null 2>&1 || return 1
    fi
    e=$(date +%s%N)
    cpu=-
    [ $have_time = 1 ] && cpu=$(awk '{printf "%.0f", ($1 + $2) * 1000}' "$tmp/cpu")
    echo "$(( (e - s) / 1000000 )) $cpu"
}

median() { sort -n | awk '{v[NR] = $1} END {if (NR == 0) print "-"; else if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }

for mode in figures no-figures; do
    flag=""
    [ $mode = no-figures ] && flag=--no-figures
    : >"$tmp/new.$mode"
    : >"$tmp/old.$mode"
    i=0
    while [ $i -lt "$runs" ]; do
        one "$new" reproduce $flag >>"$tmp/new.$mode" || { echo "bench_figures: $new reproduce failed" >&2; exit 1; }
        if [ -n "$old" ]; then
            one "$old" reproduce $flag >>"$tmp/old.$mode" || { echo "bench_figures: $old reproduce failed" >&2; exit 1; }
        fi
        i=$((i + 1))
    done
done
printf 'load average: %s\n' "$(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null)"
printf '%-34s %-12s %14s %14s\n' "reproduce, $runs runs (medians)" binary "wall [ms]" "cpu [ms]"
for mode in figures no-figures; do
    for b in new old; do
        [ $b = old ] && [ -z "$old" ] && continue
        f="$tmp/$b.$mode"
        name=$new
        [ $b = old ] && name=$old
        label="--out DIR"
        [ $mode = no-figures ] && label="--out DIR --no-figures"
        printf '%-34s %-12s %14s %14s\n' "$label" "$name" \
            "$(cut -d' ' -f1 "$f" | median)" "$(cut -d' ' -f2 "$f" | grep -v '^-$' | median)"
    done
done
