#!/bin/sh
# cairo is loaded at run time (cli/write/canvas.c, issue 15): commands that
# draw no figure never load libcairo.so.2, and a figure command that cannot
# load it fails with a one-line error naming the library and the reason,
# writing nothing.  Test hook: SOMAC_TEST_CAIRO=SONAME (canvas.h).
# Usage: test_cairo_load.sh SOMAC
set -u
somac=$1
case $somac in /*) ;; *) somac=$(pwd)/$somac ;; esac
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/w" "$tmp/ld" || exit 1
cd "$tmp/w" || exit 1
pass=0 fail=0
check() { if eval "$2"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $1"; fi; }
one_line() { [ "$(wc -l <"$1")" = 1 ]; }
# no staging or aside directory of somac left here
clean() { [ -z "$(find . -name '*.somac-*' | head -1)" ]; }
# the tree under $1 (names and contents)
snap() { (cd "$1" && find . -print | sort | while IFS= read -r f; do
    if [ -f "$f" ]; then printf '%s %s\n' "$f" "$(cksum <"$f")"; else printf '%s\n' "$f"; fi
    done) }
# the libraries the dynamic loader opened for "$@" (LD_DEBUG=libs), in $log
log=$tmp/ld.log
libs() { rm -f "$tmp"/ld/*; LD_DEBUG=libs LD_DEBUG_OUTPUT="$tmp/ld/x" "$@" >/dev/null 2>&1
         cat "$tmp"/ld/* >"$log" 2>/dev/null; }

# ---- no figure, no cairo ----
libs "$somac" --version
# (libc: jansson and the others may be linked in statically, SOMAC_STATIC_DEPS)
check "LD_DEBUG sees the loader open the libraries somac is linked with" \
      "grep -q 'libc\\.so\\.6' \"\$log\""
check "--version does not load cairo" "! grep -q 'libcairo' \"\$log\""
libs "$somac" reproduce --no-figures --out d
check "reproduce --no-figures succeeds" "[ -s d/results.json ]"
check "reproduce --no-figures does not load cairo" "! grep -q 'libcairo' \"\$log\""
libs "$somac" design
check "design does not load cairo" "! grep -q 'libcairo' \"\$log\""

if ! command -v gnuplot >/dev/null 2>&1; then
    echo "skip: figure commands (gnuplot not on PATH)"
    echo "test_cairo_load: $pass passed, $fail failed"
    [ $fail = 0 ]
    exit
fi

# ---- a figure loads it ----
libs "$somac" shape --theta 30deg --free 3 --out s
check "shape --out draws its figure" "[ -s s/shape.png ]"
check "shape --out loads libcairo.so.2" "grep -q 'libcairo.so.2' \"\$log\""

# ---- cairo missing, or without its functions: one line, nothing written ----
before=$(snap d)
before_s=$(snap s)
SOMAC_TEST_CAIRO=libcairo-missing.so.2 "$somac" reproduce --out d >out 2>err
rc=$?
check "reproduce, cairo missing: exit 1, nothing on stdout" "[ $rc = 1 ] && [ ! -s out ]"
check "reproduce, cairo missing: one line naming the library and the reason" \
      "one_line err && grep -q 'cannot load libcairo-missing.so.2 for the figures: .*cannot open shared object file' err"
check "reproduce, cairo missing: d as it was, no staging left" "[ \"\$(snap d)\" = \"\$before\" ] && clean"
SOMAC_TEST_CAIRO=libm.so.6 "$somac" reproduce --out d >out 2>err
rc=$?
check "reproduce, a library without cairo's functions: exit 1, one line naming the symbol" \
      "[ $rc = 1 ] && one_line err && grep -q 'cannot load libm.so.6 for the figures: .*undefined symbol: cairo_' err"
check "reproduce, a library without cairo's functions: d as it was" "[ \"\$(snap d)\" = \"\$before\" ] && clean"
SOMAC_TEST_CAIRO=libcairo-missing.so.2 "$somac" shape --theta 30deg --free 3 --out s >out 2>err
rc=$?
check "shape --out, cairo missing: exit 1, one line, s as it was" \
      "[ $rc = 1 ] && one_line err && grep -q 'libcairo-missing.so.2' err && [ \"\$(snap s)\" = \"\$before_s\" ] && clean"

echo "test_cairo_load: $pass passed, $fail failed"
[ $fail = 0 ]
