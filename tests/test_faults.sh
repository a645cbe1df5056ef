#!/bin/sh
# Fault tests of the output path (issue 8, items 1-5): after every fault the
# output directory is all old or all new and no staging directory is left.
# Cases that need root and tmpfs mounts are skipped with a note otherwise.
# Test hooks used: SOMAC_TEST_FAIL_RENAME, SOMAC_TEST_FAIL_WRITE,
# SOMAC_TEST_NO_EXCHANGE, SOMAC_TEST_STOP (see cli/outdir.h).
# Usage: test_faults.sh SOMAC
set -u
somac=$1
start=$(pwd)
case $somac in /*) ;; *) somac=$(pwd)/$somac ;; esac
tmp=$(mktemp -d) || exit 1
mounts=""
cleanup() {
    for m in $mounts; do umount "$m" 2>/dev/null; done
    chmod -R u+w "$tmp" 2>/dev/null
    rm -rf "$tmp"
}
trap cleanup EXIT
pass=0 fail=0 skip=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $1"; }
check() { if eval "$2"; then ok; else bad "$1"; fi; }
note() { skip=$((skip + 1)); echo "skip: $1"; }

# the tree under $1 (names, types, contents) as one line per entry
snap() { (cd "$1" && find . -print | sort | while IFS= read -r f; do
    if [ -f "$f" ] && [ ! -L "$f" ]; then printf '%s %s\n' "$f" "$(cksum <"$f")"
    else printf '%s %s\n' "$f" "$(stat -c %F "$f")"; fi; done) }
# no staging or aside directory of somac anywhere below $1
clean() { [ -z "$(find "$1" -name '*.somac-staging.*' -o -name '*.somac-old.*' | head -1)" ]; }
# a PNG that ends with its IEND chunk, an SVG that ends with </svg>
png_ok() { head -c 8 "$1" | od -An -tx1 | grep -q '89 50 4e 47 0d 0a 1a 0a' &&
           [ "$(tail -c 12 "$1" | od -An -tx1 | tr -d ' \n')" = 0000000049454e44ae426082 ]; }
svg_ok() { [ "$(tr -d ' \n\r' <"$1" | tail -c 6)" = '</svg>' ]; }
figs_ok() { for p in "$1"/*.png; do png_ok "$p" || return 1; done
            for p in "$1"/*.svg; do svg_ok "$p" || return 1; done; }
# wait until process $1 is stopped (SIGSTOP from a test hook) or gone
wait_stopped() { i=0; while [ $i -lt 600 ]; do
    st=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -c1)
    [ "$st" = T ] && return 0; [ -z "$st" ] || [ "$st" = Z ] && return 1
    sleep 0.05; i=$((i + 1)); done; return 1; }
# all_new OLD DIR: each of the 9 files of 'reproduce --no-figures' in DIR
# differs from the snapshot OLD (a run with another field strength)
tables='\./(table1|fig5_pivot_errors|fig6_field_sweep|fig6_distance_sweep|fig6_efficiency|fig7_shapes|fig9_advance)\.csv |\./results\.json |\./report\.md '
all_new() { printf '%s\n' "$1" | grep -E "$tables" >old.snap; snap "$2" | grep -E "$tables" >new.snap
            [ "$(wc -l <new.snap)" = 9 ] && ! grep -qxFf old.snap new.snap; }
one_line() { [ "$(wc -l <"$1")" = 1 ]; }

have_gnuplot=0
command -v gnuplot >/dev/null 2>&1 && have_gnuplot=1
can_mount=0
if [ "$(id -u)" = 0 ] && mkdir "$tmp/probe" && mount -t tmpfs -o size=64k tmpfs "$tmp/probe" 2>/dev/null; then
    umount "$tmp/probe" && can_mount=1
fi
rmdir "$tmp/probe" 2>/dev/null
mnt() { mkdir -p "$2" && mount -t tmpfs -o "$1" tmpfs "$2" && mounts="$2 $mounts"; }

R="reproduce --no-figures"
cd "$tmp" || exit 1
mkdir empty_bin

# ---- item 2: an output name taken by a directory; the double free ----
"$somac" $R --out d >/dev/null 2>&1
rm d/report.md && mkdir -p d/report.md/x && echo mine >d/notes.txt
before=$(snap d)
"$somac" $R --out d --set field.strength=35mT >out 2>err
rc=$?
check "item 2: directory in the way exits 1 (not 134)" "[ $rc = 1 ]"
check "item 2: one-line message naming report.md" "one_line err && grep -q 'report.md: is a directory' err"
check "item 2: DIR unchanged" "[ \"\$(snap d)\" = \"\$before\" ]"
check "item 2: no staging left" "clean ."
rm -r d/report.md
"$somac" $R --out d --set field.strength=35mT >/dev/null 2>&1
check "item 2: then succeeds whole" "[ $? = 0 ] && grep -q '|B| = 35 mT' d/report.md && grep -q 35 d/results.json"
check "item 2: files of the old DIR kept" "[ \"\$(cat d/notes.txt)\" = mine ]"
check "item 2: no staging left after success" "clean ."

# ---- failed rename (the swap), with and without RENAME_EXCHANGE ----
before=$(snap d)
SOMAC_TEST_FAIL_RENAME=1 "$somac" $R --out d >/dev/null 2>err
check "failed exchange exits 1" "[ $? = 1 ] && one_line err && grep -q 'Input/output error' err"
check "failed exchange: DIR all old" "[ \"\$(snap d)\" = \"\$before\" ] && clean ."
SOMAC_TEST_NO_EXCHANGE=1 SOMAC_TEST_FAIL_RENAME=1 "$somac" $R --out d >/dev/null 2>err
check "fallback, failed rename aside: exit 1, DIR all old" "[ $? = 1 ] && [ \"\$(snap d)\" = \"\$before\" ] && clean ."
SOMAC_TEST_NO_EXCHANGE=1 SOMAC_TEST_FAIL_RENAME=2 "$somac" $R --out d >/dev/null 2>err
check "fallback, failed rename in: exit 1, DIR rolled back" "[ $? = 1 ] && [ \"\$(snap d)\" = \"\$before\" ] && clean ."
SOMAC_TEST_NO_EXCHANGE=1 "$somac" $R --out d --set field.strength=45mT >/dev/null 2>err
check "fallback: succeeds whole" "[ $? = 0 ] && grep -q '|B| = 45 mT' d/report.md && [ -s d/notes.txt ] && clean ."
SOMAC_TEST_FAIL_RENAME=1 "$somac" $R --out newdir >/dev/null 2>err
check "failed rename of a new DIR: exit 1, nothing created" "[ $? = 1 ] && [ ! -e newdir ] && clean ."

# ---- failed write ----
for n in 1 5 9; do
    before=$(snap d)
    SOMAC_TEST_FAIL_WRITE=$n "$somac" $R --out d --set field.strength=36mT >out 2>err
    check "write $n fails: exit 1, one line, nothing on stdout" "[ $? = 1 ] && one_line err && grep -q 'No space left' err && [ ! -s out ]"
    check "write $n fails: DIR all old, no staging" "[ \"\$(snap d)\" = \"\$before\" ] && clean ."
done

# ---- read-only parent ----
if [ "$(id -u)" != 0 ]; then
    mkdir rop && "$somac" $R --out rop/w >/dev/null 2>&1 && chmod a-w rop
    "$somac" $R --out rop/x >/dev/null 2>err
    check "read-only parent: exit 1, one line" "[ $? = 1 ] && one_line err && [ ! -e rop/x ] && clean rop"
    "$somac" $R --out rop/w --set field.strength=36mT >/dev/null 2>err
    check "read-only parent, writable DIR: committed in place" "[ $? = 0 ] && grep -q '36 mT' rop/w/report.md && [ -z \"\$(ls -A rop/w | grep somac)\" ]"
elif [ $can_mount = 1 ]; then
    mnt size=4m rop && "$somac" $R --out rop/x >/dev/null 2>&1 && mount -o remount,ro rop
    before=$(snap rop/x)
    "$somac" $R --out rop/x --set field.strength=36mT >/dev/null 2>err
    check "read-only parent, DIR exists: exit 1, one line, all old" "[ $? = 1 ] && one_line err && [ \"\$(snap rop/x)\" = \"\$before\" ] && clean rop"
    "$somac" $R --out rop/y >/dev/null 2>err
    check "read-only parent, new DIR: exit 1, nothing created" "[ $? = 1 ] && one_line err && [ ! -e rop/y ]"
else
    note "read-only parent: root without mount(8); chmod does not stop root"
fi

# ---- DIR is a mount point (item 5): staged inside, committed under a journal ----
if [ $can_mount = 1 ]; then
    mnt size=4m mp && echo keep >mp/keep.txt
    "$somac" $R --out mp >out 2>err
    check "mount point: written, exit 0" "[ $? = 0 ] && [ -s mp/report.md ] && [ -s mp/results.json ] && [ \"\$(cat mp/keep.txt)\" = keep ]"
    check "mount point: no staging or journal left" "clean . && [ -z \"\$(ls -A mp | grep somac)\" ]"
    if [ $have_gnuplot = 1 ]; then
        "$somac" reproduce --out mp >/dev/null 2>err
        check "mount point: with figures, exit 0, complete" "[ $? = 0 ] && figs_ok mp && [ -z \"\$(ls -A mp | grep somac)\" ]"
    fi
    before=$(snap mp)
    SOMAC_TEST_FAIL_RENAME=1 "$somac" $R --out mp --set field.strength=36mT >/dev/null 2>err
    check "mount point, journal not written: exit 1, one line, all old" "[ $? = 1 ] && one_line err && [ \"\$(snap mp)\" = \"\$before\" ] && [ -z \"\$(ls -A mp | grep somac)\" ]"
    SOMAC_TEST_FAIL_WRITE=2 "$somac" $R --out mp --set field.strength=36mT >/dev/null 2>err
    check "mount point, failed write: exit 1, all old" "[ $? = 1 ] && [ \"\$(snap mp)\" = \"\$before\" ] && [ -z \"\$(ls -A mp | grep somac)\" ]"
    mv mp/results.json results.json.keep && mkdir mp/results.json
    way=$(snap mp)
    "$somac" $R --out mp --set field.strength=36mT >/dev/null 2>err
    check "mount point, directory in the way: exit 1, all old" "[ $? = 1 ] && grep -q 'results.json: is a directory' err && [ \"\$(snap mp)\" = \"\$way\" ] && [ -z \"\$(ls -A mp | grep somac)\" ]"
    rmdir mp/results.json && mv results.json.keep mp/results.json
    SOMAC_TEST_FAIL_RENAME=3 "$somac" $R --out mp --set field.strength=37mT >/dev/null 2>err
    check "mount point, rename fails after the journal: exit 1, says the next run completes" "[ $? = 1 ] && one_line err && grep -q 'next somac run' err"
    SOMAC_TEST_FAIL_WRITE=1 "$somac" $R --out mp >/dev/null 2>&1
    check "mount point: the next run rolls the journal forward, all new" "all_new \"\$before\" mp && [ -z \"\$(ls -A mp | grep somac)\" ]"
    before=$(snap mp)
    for point in 3 swap journal; do
        SOMAC_TEST_STOP=$point "$somac" $R --out mp --set field.strength=38mT >/dev/null 2>&1 &
        pid=$!
        if wait_stopped $pid; then
            kill -KILL $pid; wait $pid 2>/dev/null
            SOMAC_TEST_FAIL_WRITE=1 "$somac" $R --out mp >/dev/null 2>&1
            if [ $point = journal ]; then
                check "mount point, SIGKILL after the journal: next run rolls forward, all new" "all_new \"\$before\" mp && [ -z \"\$(ls -A mp | grep somac)\" ]"
                before=$(snap mp)
            else
                check "mount point, SIGKILL at $point: next run cleans up, all old" "[ \"\$(snap mp)\" = \"\$before\" ] && [ -z \"\$(ls -A mp | grep somac)\" ]"
            fi
        else
            bad "mount point, SIGKILL at $point: the run did not stop at the hook"
        fi
    done
else
    note "DIR as a mount point: needs root and tmpfs"
fi

# ---- DIR is the current directory: committed in place, the shell's cwd stays ----
mkdir cw && echo mine >cw/keep.txt
ino=$(stat -c %i cw)
(cd cw && "$somac" $R --out . >/dev/null 2>err && "$somac" $R --out ../cw --set field.strength=36mT >/dev/null 2>>err)
check "--out . and --out ../cw from inside: exit 0, same directory, files kept" "[ $? = 0 ] && [ \$(stat -c %i cw) = $ino ] && grep -q '36 mT' cw/report.md && [ -s cw/keep.txt ] && [ -z \"\$(ls -A cw | grep somac)\" ] && clean ."

# ---- signals mid-run (test hook: stop after the 4th file) ----
"$somac" $R --out sig >/dev/null 2>&1 && echo mine >sig/notes.txt
before=$(snap sig)
for sn in INT:2 TERM:15 HUP:1; do
    s=${sn%:*} num=${sn#*:}
    SOMAC_TEST_STOP=4 env --default-signal "$somac" $R --out sig --set field.strength=36mT >/dev/null 2>&1 &
    pid=$!
    if wait_stopped $pid; then
        check "SIG$s: staging exists while stopped" "! clean ."
        kill -$s $pid; kill -CONT $pid
        wait $pid
        rc=$?
        check "SIG$s mid-run: dies of the signal" "[ $rc = $((128 + num)) ]"
        check "SIG$s mid-run: DIR all old, no staging" "[ \"\$(snap sig)\" = \"\$before\" ] && clean ."
    else
        bad "SIG$s: the run did not stop at the hook"
    fi
done
# SIGINT during the commit (signals held there, in every thread): the commit
# completes, then the run dies of SIGINT
SOMAC_TEST_STOP=swap env --default-signal "$somac" $R --out sig --set field.strength=37mT >/dev/null 2>&1 &
pid=$!
if wait_stopped $pid; then
    kill -INT $pid; kill -CONT $pid
    wait $pid
    check "SIGINT during the commit: dies of it after, DIR all new" "[ $? = 130 ] && all_new \"\$before\" sig && [ -s sig/notes.txt ] && clean ."
else
    bad "SIGINT during the commit: the run did not stop at the hook"
fi
before=$(snap sig)
# SIGKILL: staging stays and the next run on DIR removes it; killed between
# the two renames of the fallback (DIR aside), the next run renames it back
for point in 4 swap aside; do
    noex=""
    [ $point = aside ] && noex=1
    SOMAC_TEST_NO_EXCHANGE=$noex SOMAC_TEST_STOP=$point "$somac" $R --out sig --set field.strength=36mT >/dev/null 2>&1 &
    pid=$!
    if wait_stopped $pid; then
        kill -KILL $pid; wait $pid 2>/dev/null
        if [ $point = aside ]; then
            check "SIGKILL between the renames: DIR is aside" "[ ! -e sig ]"
        else
            check "SIGKILL at $point: DIR all old" "[ \"\$(snap sig)\" = \"\$before\" ]"
        fi
        SOMAC_TEST_FAIL_WRITE=1 "$somac" $R --out sig >/dev/null 2>&1
        check "SIGKILL at $point: the next run cleans up, DIR all old" "clean . && [ \"\$(snap sig)\" = \"\$before\" ]"
    else
        bad "SIGKILL at $point: the run did not stop at the hook"
    fi
done
# staging of a live process is left alone; of a dead one removed
mkdir .sig.somac-staging.1.abcdef
sh -c 'exit 0' & dead=$!; wait $dead
mkdir ".sig.somac-staging.$dead.abcdef"
"$somac" $R --out sig >/dev/null 2>&1
check "staging of a live PID kept, of a dead PID removed" "[ -d .sig.somac-staging.1.abcdef ] && [ ! -e .sig.somac-staging.$dead.abcdef ]"
rmdir .sig.somac-staging.1.abcdef

# ---- gnuplot absent, failing, or writing truncated files ----
for cmd in "sweep --vary field.strength=35mT:45mT:5mT" "efficiency" "reproduce"; do
    n=0
    for i in 1 2 3 4 5 6 7 8 9 10; do
        PATH="$tmp/empty_bin" "$somac" $cmd --out nognu >out 2>err
        rc=$?
        [ $rc = 1 ] && one_line err && grep -q 'gnuplot not found on PATH' err && [ ! -e nognu ] && clean . && n=$((n + 1))
    done
    check "gnuplot absent: ${cmd%% *} --out exits 1 with one line, 10 of 10 (got $n)" "[ $n = 10 ]"
done
check "gnuplot absent: reproduce suggests --no-figures" "grep -q -- --no-figures err"
mkdir fake1 fake2 fake3
printf '#!/bin/sh\nexit 0\n' >fake1/gnuplot
cat >fake2/gnuplot <<'EOF'
#!/bin/sh
# reads the commands, writes every output as a bare PNG signature, exits 0
while IFS= read -r l; do
    case $l in "set output '"*) f=${l#*\'}; f=${f%\'}; printf '\211PNG\r\n\032\n' >"$f" ;; esac
done
exit 0
EOF
cat >fake3/gnuplot <<'EOF'
#!/bin/sh
echo "line 1: undefined variable" >&2
echo "  line 2 of the error: broken" >&2
exit 3
EOF
chmod +x fake1/gnuplot fake2/gnuplot fake3/gnuplot
"$somac" reproduce --out fg >/dev/null 2>&1
before=$(snap fg)
for k in 1 2 3; do
    n=0
    for i in 1 2 3 4 5; do
        PATH="$tmp/fake$k" "$somac" reproduce --out fg --set field.strength=36mT >out 2>err
        rc=$?
        [ $rc = 1 ] && one_line err && [ "$(snap fg)" = "$before" ] && clean . && n=$((n + 1))
    done
    check "fake gnuplot $k: exit 1 (never 141), one line, DIR all old, 5 of 5 (got $n)" "[ $n = 5 ]"
done
check "fake gnuplot 3: its last error line is in the message" "grep -q 'exit status 3.*line 2 of the error' err"
PATH="$tmp/fake2" "$somac" sweep --vary field.strength=35mT:45mT:5mT --out fg2 >out 2>err
check "truncated figure: sweep fails naming the file" "[ $? = 1 ] && grep -q 'sweep.png incomplete' err && [ ! -e fg2 ] && clean ."

# ---- a path with quotes, spaces, a newline and a command ----
if [ $have_gnuplot = 1 ]; then
    mkdir q && cd q || exit 1
    "$somac" sweep --vary field.strength=35mT:45mT:5mT --out "x';touch PWNED;'" >/dev/null 2>err
    check "--out \"x';touch PWNED;'\": exit 0, figures complete" "[ $? = 0 ] && figs_ok \"x';touch PWNED;'\" && [ -s \"x';touch PWNED;'/sweep.csv\" ]"
    weird="it's a \"dir\" \$(touch PWNED) \`touch PWNED\` ';touch PWNED;'
second line"
    "$somac" sweep --vary field.strength=35mT:45mT:5mT --out "$weird" >/dev/null 2>err
    check "weird path: sweep exits 0" "[ $? = 0 ] && figs_ok \"\$weird\""
    "$somac" efficiency --out "$weird" >/dev/null 2>err
    check "weird path: efficiency exits 0, sweep files kept" "[ $? = 0 ] && figs_ok \"\$weird\" && [ -s \"\$weird/sweep.png\" ] && [ -s \"\$weird/efficiency.png\" ]"
    "$somac" reproduce --out "$weird/it's" >/dev/null 2>err
    check "weird path: reproduce exits 0 with every figure complete" "[ $? = 0 ] && [ \$(set -- \"\$weird/it's\"/*.png; echo \$#) = 8 ] && figs_ok \"\$weird/it's\""
    cd "$tmp" || exit 1
    check "no file PWNED anywhere" "[ -z \"\$(find \"$tmp\" \"$start\" -maxdepth 3 -name PWNED 2>/dev/null | head -1)\" ] && [ ! -e /PWNED ]"
    check "weird path: no staging left" "clean ."
else
    note "gnuplot not installed: quoted paths checked without figures only"
fi

# ---- disk full (item 3) ----
if [ $can_mount = 1 ] && [ $have_gnuplot = 1 ]; then
    "$somac" reproduce --out full >/dev/null 2>&1
    need=$(du -sk full | cut -f1)
    for size in 256k 768k 1024k 1120k 1200k; do
        mnt "size=$size" "df$size"
        "$somac" reproduce --out "df$size/o" >/dev/null 2>err
        rc=$?
        check "disk $size, new DIR: exit 1 and nothing, or exit 0 and complete (rc $rc)" \
              "{ [ $rc = 1 ] && one_line err && [ ! -e df$size/o ]; } || { [ $rc = 0 ] && figs_ok df$size/o && [ \$(set -- df$size/o/*; echo \$#) = 37 ]; }"
        check "disk $size: no staging left" "clean df$size"
        "$somac" $R --out "df$size/p" >/dev/null 2>&1
        if [ -d "df$size/p" ]; then
            before=$(snap "df$size/p")
            "$somac" reproduce --out "df$size/p" --set field.strength=36mT >/dev/null 2>err
            rc=$?
            check "disk $size, old DIR: all old on failure, all new on success (rc $rc)" \
                  "{ [ $rc = 1 ] && [ \"\$(snap df$size/p)\" = \"\$before\" ]; } || { [ $rc = 0 ] && figs_ok df$size/p && grep -q '36 mT' df$size/p/report.md; }"
            check "disk $size, old DIR: no staging left" "clean df$size"
        fi
    done
    check "the full output ($need k) does not fit 1120k: that run failed" "[ $need -le 1120 ] || [ ! -e df1120k/o ]"
else
    note "disk full: needs root, tmpfs and gnuplot"
fi

# ---- SIGINT while gnuplot runs: the child is killed too ----
if [ $have_gnuplot = 1 ]; then
    SOMAC_TEST_STOP=gnuplot env --default-signal "$somac" reproduce --out gi >/dev/null 2>&1 &
    pid=$!
    if wait_stopped $pid; then
        gp=$(cat /proc/$pid/task/$pid/children 2>/dev/null)
        kill -INT $pid; kill -CONT $pid
        wait $pid
        check "SIGINT during gnuplot: dies of SIGINT, nothing left" "[ $? = 130 ] && [ ! -e gi ] && clean ."
        alive=0
        for c in $gp; do
            st=$(sed 's/.*) //' "/proc/$c/stat" 2>/dev/null | cut -c1)
            [ -n "$st" ] && [ "$st" != Z ] && alive=1
        done
        check "SIGINT during gnuplot: gnuplot killed (pid ${gp:-?})" "[ -n \"$gp\" ] && [ $alive = 0 ]"
    else
        bad "SIGINT during gnuplot: the run did not stop at the hook"
    fi
else
    note "SIGINT during gnuplot: gnuplot not installed"
fi

echo "faults: $pass passed, $fail failed, $skip skipped"
[ $fail = 0 ]
