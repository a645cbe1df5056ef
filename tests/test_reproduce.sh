#!/bin/sh
# End-to-end: 'somac reproduce' writes every table, figure and the report; a
# failing run leaves the target directory as it was.
# Usage: test_reproduce.sh SOMAC
set -u
somac=$1
tmp=$(mktemp -d) || exit 1
trap 'chmod -R u+w "$tmp"; rm -rf "$tmp"' EXIT
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $1"; fi; }

figs=1
command -v gnuplot >/dev/null 2>&1 || figs=0
if [ $figs = 1 ]; then
    "$somac" reproduce --out "$tmp/out" >"$tmp/stdout" 2>"$tmp/stderr"
    check "reproduce exits 0" "[ $? = 0 ]"
    for f in fig5_pivot_errors fig6abc_field fig6def_distance fig6g_nonoptimized \
             fig6hi_efficiency fig7_shapes fig9_advance; do
        for e in png svg gp dat; do
            check "$f.$e written" "[ -s '$tmp/out/$f.$e' ]"
        done
        check "$f.png is a PNG" "head -c 8 '$tmp/out/$f.png' | grep -q PNG"
        check "$f.svg is SVG" "grep -q '<svg' '$tmp/out/$f.svg'"
    done
    check "no gnuplot warnings" "! grep -q -i 'warning\|unable' '$tmp/stderr'"
    # the .gp scripts re-run as the README says
    (cd "$tmp/out" && gnuplot -e "set term pngcairo; set output 'again.png'" fig7_shapes.gp) 2>/dev/null
    check "fig7_shapes.gp re-runs" "[ -s '$tmp/out/again.png' ]"
else
    echo "note: gnuplot not found; figures not checked"
fi
"$somac" reproduce --no-figures --out "$tmp/tables" >/dev/null 2>&1
check "reproduce --no-figures exits 0" "[ $? = 0 ]"
for f in table1.csv fig5_pivot_errors.csv fig6_field_sweep.csv fig6_distance_sweep.csv \
         fig6_efficiency.csv fig7_shapes.csv fig9_advance.csv results.json report.md; do
    check "$f written" "[ -s '$tmp/tables/$f' ]"
done
check "no figures with --no-figures" "! ls '$tmp/tables' | grep -q png"
check "report sets paper beside ours" "grep -q '| 1 | 3.81 | 3.8108 |' '$tmp/tables/report.md'"
check "no staging directory left" "! ls -a '$tmp' | grep -q 'somac-staging\|somac-old\|partial'"

# a failure leaves an existing directory untouched (and keeps other files)
mkdir "$tmp/keep" && echo mine >"$tmp/keep/notes.txt"
"$somac" reproduce --no-figures --out "$tmp/keep" --set field.beta=95deg >/dev/null 2>&1
check "bad design exits 3" "[ $? = 3 ]"
check "target untouched" "[ \"\$(ls '$tmp/keep')\" = notes.txt ]"
"$somac" reproduce --no-figures --out "$tmp/keep" >/dev/null 2>&1
check "existing files kept" "[ -s '$tmp/keep/notes.txt' ] && [ -s '$tmp/keep/report.md' ]"
# an unwritable parent: error, nothing written
mkdir "$tmp/ro" && chmod a-w "$tmp/ro"
if [ "$(id -u)" != 0 ]; then
    "$somac" reproduce --no-figures --out "$tmp/ro/x" >/dev/null 2>"$tmp/err"
    check "unwritable parent exits 1" "[ $? = 1 ]"
    check "one-line error" "[ \$(wc -l <'$tmp/err') = 1 ]"
fi
echo "reproduce: $pass passed, $fail failed"
[ $fail = 0 ]
