#!/bin/sh
# somac tolerance from the command line (issue 14): 1 vs 2 threads give
# byte-identical output; somac-mpi on 1 and 2 ranks gives the output of one
# process (when SOMAC_MPI and MPIRUN are given); a bad [tolerance] section is
# exit 3 with one line naming file:line:key; --out writes the report.
# Usage: test_tolerance.sh SOMAC [SOMAC_MPI MPIRUN]
set -u
somac=$1
mpi=${2:-}
mpirun=${3:-}
d=$(mktemp -d) || exit 1
trap 'rm -rf "$d"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
args="tolerance --samples 300 --sobol 40 --seed 7 --gamma 60deg:180deg:60deg --json"

"$somac" $args --threads 1 >"$d/t1.json" || fail "1 thread"
"$somac" $args --threads 2 >"$d/t2.json" || fail "2 threads"
cmp -s "$d/t1.json" "$d/t2.json" || fail "1 and 2 threads differ"
grep -q '"samples": 300' "$d/t1.json" || fail "samples not 300"

if [ -n "$mpi" ] && [ -n "$mpirun" ]; then
    flags="--allow-run-as-root --oversubscribe --bind-to none"
    # Open MPI leaks inside MPI_Init/its components (unloaded at exit, so not
    # suppressible by name): leak checking off for somac-mpi only; the same
    # tolerance code is leak-checked in the runs of somac above.
    for n in 1 2; do
        # shellcheck disable=SC2086
        ASAN_OPTIONS="${ASAN_OPTIONS:-}:detect_leaks=0" \
            "$mpirun" $flags -n $n "$mpi" $args --threads 1 >"$d/r$n.json" || fail "mpirun -n $n"
        cmp -s "$d/t1.json" "$d/r$n.json" || fail "$n ranks differ from one process"
    done
    echo "mpi: 1 and 2 ranks identical to one process"
fi

# zero tolerances: the nominal numbers (sd 0, tip and shape error 0)
printf '[tolerance]\n' >"$d/zero.ini"
"$somac" tolerance "$d/zero.ini" --samples 20 --sobol 0 --gamma 130deg:130deg:10deg --json \
    >"$d/zero.json" || fail "zero tolerances"
"$somac" advance --gamma 130deg --json >"$d/adv.json" || fail "advance"
if command -v jq >/dev/null 2>&1; then
    a=$(jq '.sigma' "$d/adv.json")
    z=$(jq '.statistics[1].sigma.mean' "$d/zero.json")
    [ "$a" = "$z" ] || fail "zero tolerance sigma $z is not the advancement's $a"
    [ "$(jq '.statistics[1].tip.max' "$d/zero.json")" = 0 ] || fail "zero tolerance tip error"
    # --scale 0 switches the default set off: the same nominal numbers
    "$somac" tolerance --scale 0 --samples 20 --sobol 0 --gamma 130deg:130deg:10deg --json \
        >"$d/scale0.json" || fail "--scale 0"
    [ "$(jq '.statistics[1].sigma.mean' "$d/scale0.json")" = "$a" ] || fail "--scale 0 sigma"
fi

# bad sections: exit 3, one line, file:line:key
printf '[field]\nstrength = 40 mT\n[tolerance]\nfield = normal 2 mm\n' >"$d/bad.ini"
"$somac" tolerance "$d/bad.ini" --samples 10 >"$d/out" 2>"$d/err"
rc=$?
[ $rc -eq 3 ] || fail "bad unit: exit $rc, expected 3"
[ ! -s "$d/out" ] || fail "bad unit: something on stdout"
[ "$(wc -l <"$d/err")" -eq 1 ] || fail "bad unit: not one line"
grep -q "bad.ini:4: tolerance.field:" "$d/err" || fail "bad unit: $(cat "$d/err")"
printf '[tolerance]\nbogus = normal 1 %%\n' >"$d/bad2.ini"
"$somac" tolerance "$d/bad2.ini" --samples 10 >/dev/null 2>"$d/err"
[ $? -eq 3 ] && grep -q "bad2.ini:2: tolerance.bogus: unknown key" "$d/err" || fail "unknown key"
"$somac" tolerance --samples 0 >/dev/null 2>&1
[ $? -eq 2 ] || fail "--samples 0 accepted"

# --out: the report answers the paper's question
"$somac" tolerance --samples 200 --sobol 20 --out "$d/o" --no-figures >/dev/null || fail "--out"
for f in tolerance.csv sobol.csv tolerance.json tolerance.md; do
    [ -s "$d/o/$f" ] || fail "--out: no $f"
done
grep -q "Do these tolerances explain the measured errors" "$d/o/tolerance.md" || fail "tolerance.md"
echo "test_tolerance.sh: ok"
