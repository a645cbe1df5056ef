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

# a PDF: "%PDF-" first, "%%EOF" last (a newline after it allowed)
pdf_ok() { [ "$(head -c 5 "$1")" = '%PDF-' ] && tail -c 8 "$1" | tr -d '\r\n' | grep -q '%%EOF$'; }
# "W,H" from a PNG's IHDR (bytes 16..23, big-endian) and from a .gp header
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{printf "%d,%d", (($1*256+$2)*256+$3)*256+$4, (($5*256+$6)*256+$7)*256+$8}'; }
gp_size() { sed -n 's/.*pngcairo size \([0-9]*,[0-9]*\);.*/\1/p' "$1" | head -1; }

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
    # the same figures, the same SVG bytes: cairo's surface ids come from a
    # counter of the process that the figure thread's timing moved; somac
    # renumbers them (figure.c); a second run (its threads timed otherwise)
    "$somac" reproduce --out "$tmp/again" >/dev/null 2>&1
    for f in "$tmp/out"/*.svg; do
        check "$(basename "$f") the same in a second run" "cmp -s '$f' '$tmp/again/$(basename "$f")'"
    done
    check "SVG surface ids numbered from 1" "grep -q 'id=\"surface1\"' '$tmp/out/fig9_advance.svg'"
    rm -rf "$tmp/again"
    # figures drawn by somac (issue 12 item 8): a PDF beside each PNG and SVG,
    # complete (its header, %%EOF at the end); each PNG as large as the .gp
    # header says the layout asked for (IHDR width and height)
    for f in fig5_pivot_errors fig6abc_field fig6def_distance fig6g_nonoptimized \
             fig6hi_efficiency fig7_shapes fig9_advance fig_gradient; do
        check "$f.pdf is a complete PDF" "pdf_ok '$tmp/out/$f.pdf'"
        check "$f.png has the size in $f.gp" "[ \"\$(png_size '$tmp/out/$f.png')\" = \"\$(gp_size '$tmp/out/$f.gp')\" ]"
        check "$f.gp says somac drew the figures" "head -3 '$tmp/out/$f.gp' | grep -q 'drawn by somac'"
    done
    # somac writes the PNGs itself: an independent reader (Python's zlib)
    # checks every chunk's CRC and that the image data inflates to h rows of
    # 1 + 3 w bytes, each with a valid filter type
    if command -v python3 >/dev/null 2>&1; then
        check "every PNG decodes (CRCs, zlib stream, rows)" "python3 - '$tmp/out'/*.png <<'PY'
import struct, sys, zlib
for f in sys.argv[1:]:
    b = open(f, 'rb').read()
    assert b[:8] == b'\\x89PNG\\r\\n\\x1a\\n', f
    i, z = 8, b''
    while i < len(b):
        n, = struct.unpack('>I', b[i:i + 4])
        t, d = b[i + 4:i + 8], b[i + 8:i + 8 + n]
        assert zlib.crc32(t + d) == struct.unpack('>I', b[i + 8 + n:i + 12 + n])[0], (f, t)
        if t == b'IHDR':
            w, h, depth, ctype = struct.unpack('>IIBB', d[:10])
            assert (depth, ctype) == (8, 2), f
        if t == b'IDAT':
            z += d
        i += 12 + n
    raw = zlib.decompress(z)
    assert len(raw) == h * (1 + 3 * w), f
    assert all(raw[y * (1 + 3 * w)] <= 4 for y in range(h)), f
PY"
    fi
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
# issue 12: shapes for N = 8 wrap into rows (not a 2660 x 560 strip), and a
# 32-segment design stays readable: fig7 at most 6 panels a row (2400 px),
# rows of at least 300 px
if [ $figs = 1 ]; then
    here=$(dirname "$0")
    for n in 8 32; do
        if [ $n = 8 ]; then set -- "$here/data/eight.ini"; else set -- --set spring.segments=32 --set lumen.distance=400mm; fi
        "$somac" reproduce "$@" --out "$tmp/n$n" >/dev/null 2>"$tmp/err$n"
        check "N = $n: reproduce with figures exits 0" "[ $? = 0 ]"
        check "N = $n: 8 complete PDFs" "[ \$(ls '$tmp/n$n'/*.pdf | wc -l) = 8 ] && for p in '$tmp/n$n'/*.pdf; do pdf_ok \"\$p\" || exit 1; done"
        w=$(png_size "$tmp/n$n/fig7_shapes.png" | cut -d, -f1)
        h=$(png_size "$tmp/n$n/fig7_shapes.png" | cut -d, -f2)
        check "N = $n: fig7 ($w x $h) wraps: at most 2400 px wide, rows of at least 300 px" \
              "[ $w -le 2400 ] && [ $w -lt 2660 ] && [ $h -ge \$(( (($n - 1 + 5) / 6) * 300 )) ]"
        check "N = $n: fig7.png has the size in its .gp" "[ \"\$(png_size '$tmp/n$n/fig7_shapes.png')\" = \"\$(gp_size '$tmp/n$n/fig7_shapes.gp')\" ]"
    done
    check "fig9_advance.csv starts with its header (no # line)" "head -1 '$tmp/out/fig9_advance.csv' | grep -q '^t,theta'"
fi
echo "reproduce: $pass passed, $fail failed"
[ $fail = 0 ]
