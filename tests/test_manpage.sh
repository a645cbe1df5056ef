#!/bin/sh
# The man pages keep up with the program.  Usage: test_manpage.sh SOMAC SOURCE_DIR
#
# Asserts, for docs/somac.1:
# - every subcommand (the dispatch table of cli/somac.c and the list in
#   'somac --help') has its section, a line  .SS "somac NAME";
# - every option printed by 'somac NAME --help' (each --word) appears in that
#   section (up to the next .SS or .SH), so an option added to a --help text
#   fails here until the page describes it;
# - every exit code of cli/write/diag.h is an entry of EXIT STATUS;
# - every design-file key of src/io/keys.c and every [tolerance] key of
#   src/mc/spec.c is an entry of FILES, and every INI section is named there;
# - every installed document the page names (share/doc/somac/PATH) exists in
#   the source tree and has an install() line in CMakeLists.txt;
# - docs/somac-mpi.1 names every option of 'somac tolerance --help';
# and for docs/somac.1 and docs/somac-mpi.1: they render without a warning
# (groff -man -ww -z; mandoc -Tlint -W warning when mandoc is installed).
# The checker is first run on a copy of the page with one option removed and
# must catch it.
set -u
somac=${1:?usage: test_manpage.sh SOMAC SOURCE_DIR}
src=${2:?usage: test_manpage.sh SOMAC SOURCE_DIR}
page=$src/docs/somac.1
mpipage=$src/docs/somac-mpi.1
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT INT TERM

# the roff source of one section as plain text: \- -> -, fonts and \& dropped
section() { # PAGE HEADING-LINE
    awk -v h="$2" '
        $0 == h { on = 1; next }
        on && (/^\.SS / || /^\.SH /) { exit }
        on { print }' "$1" | sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\&//g'
}

# the subcommands: the dispatch table and the usage text
commands() {
    {
        grep -o '{"[a-z][a-z-]*", cmd_' "$src/cli/somac.c" | sed 's/{"\([^"]*\)".*/\1/'
        "$somac" --help | awk '/^Commands:/ { on = 1; next } on && /^$/ { exit }
                               on && /^  [a-z]/ { print $1 }'
    } | sort -u
}

# check_options PAGE: the option coverage; prints what is missing, 1 if any
check_options() {
    pg=$1 bad=0
    for c in $(commands); do
        if ! grep -qx ".SS \"somac $c\"" "$pg"; then
            echo "FAIL: $pg has no section .SS \"somac $c\""
            bad=1
            continue
        fi
        section "$pg" ".SS \"somac $c\"" > "$tmp/sec"
        "$somac" "$c" --help > "$tmp/help" 2>&1 || {
            echo "FAIL: somac $c --help exited non-zero"
            bad=1
        }
        for o in $(grep -oE -- '--[A-Za-z][A-Za-z0-9-]*' "$tmp/help" | sort -u); do
            grep -qE -- "$o([^A-Za-z0-9-]|\$)" "$tmp/sec" || {
                echo "FAIL: 'somac $c --help' lists $o, section \"somac $c\" of $pg does not"
                bad=1
            }
        done
    done
    # the options of 'somac --help' itself
    section "$pg" ".SH COMMON OPTIONS" > "$tmp/sec"
    for o in $("$somac" --help | grep -oE -- '(^| )-(-[a-z]+|[a-zA-Z])' | sort -u); do
        grep -qE -- "$o([^A-Za-z0-9-]|\$)" "$tmp/sec" || {
            echo "FAIL: 'somac --help' lists $o, COMMON OPTIONS of $pg does not"
            bad=1
        }
    done
    return $bad
}

fail=0

# 1. the checker catches a missing option (self-test on a damaged copy)
grep -v 'redesign' "$page" > "$tmp/damaged.1"
if check_options "$tmp/damaged.1" > "$tmp/self.out"; then
    echo "FAIL: the checker did not notice --redesign missing from a damaged page"
    fail=1
elif ! grep -q -- "sweep --help' lists --redesign" "$tmp/self.out"; then
    echo "FAIL: the checker's complaint about the damaged page does not name --redesign:"
    cat "$tmp/self.out"
    fail=1
fi

# 2. every subcommand and option
check_options "$page" || fail=1
ncmd=$(commands | wc -l)

# 3. exit codes
section "$page" ".SH EXIT STATUS" > "$tmp/sec"
for v in $(sed -n 's/^ *EXIT_[A-Z]* = \([0-9]*\).*/\1/p' "$src/cli/write/diag.h"); do
    grep -qx ".B $v" "$tmp/sec" || { echo "FAIL: exit code $v is not in EXIT STATUS"; fail=1; }
done

# 4. design keys, [tolerance] keys and INI sections under FILES
awk '/^\.SH FILES$/ { on = 1; next } on && /^\.SH / { exit } on { print }' "$page" |
    sed -e 's/\\-/-/g' -e 's/\\f[BIRP]//g' -e 's/\\&//g' > "$tmp/files"
keys=$(sed -n 's/^ *{"[^,]*, "\([a-z_]*\)", SOMAC__KEY.*/\1/p' "$src/src/io/keys.c" | sort -u)
tolkeys=$(awk '/names\[SOMAC_TOL_NPARAMS\]/ { on = 1 } on { print } on && /;/ { exit }' \
              "$src/src/mc/spec.c" | grep -o '"[a-z_]*"' | tr -d '"')
for k in $keys $tolkeys stiffness; do
    grep -qE "^\.BR? (.* )?\"?$k\"?( |,|\$)" "$tmp/files" || {
        echo "FAIL: key '$k' has no entry (.B $k) under FILES"
        fail=1
    }
done
for s in $(sed -n 's/^ *{"\([a-z]*\)", "[a-z_]*", SOMAC__KEY.*/\1/p' "$src/src/io/keys.c" | sort -u) \
         coil1 coil8 tolerance; do
    grep -q "\[$s\]" "$tmp/files" || { echo "FAIL: section [$s] is not named under FILES"; fail=1; }
done
if [ -z "$keys" ] || [ -z "$tolkeys" ]; then
    echo "FAIL: no keys read from keys.c / spec.c"
    fail=1
fi

# 5. installed documents the page names
for d in $(grep -o 'share/doc/somac/[A-Za-z0-9_./-]*[A-Za-z0-9]' "$page" "$mpipage" | cut -d: -f2 | sort -u); do
    rel=${d#share/doc/somac/}
    [ -f "$src/$rel" ] || { echo "FAIL: the page names $d, but $rel is not in the source tree"; fail=1; }
    grep -E "^ *install\(.*(FILES|DIRECTORY).*[ /]$(basename "$rel")( |\))" "$src/CMakeLists.txt" \
        > /dev/null || { echo "FAIL: the page names $d, but CMakeLists.txt does not install $rel"; fail=1; }
done

# 6. both pages render without a warning
[ -f "$mpipage" ] || { echo "FAIL: $mpipage is missing"; fail=1; }
for p in "$page" "$mpipage"; do
    [ -f "$p" ] || continue
    if command -v groff > /dev/null 2>&1; then
        groff -man -ww -z "$p" > "$tmp/warn" 2>&1
        [ -s "$tmp/warn" ] && { echo "FAIL: groff warns on $p:"; cat "$tmp/warn"; fail=1; }
    else
        echo "skip: groff is not installed; $p not rendered"
    fi
    if command -v mandoc > /dev/null 2>&1; then
        mandoc -Tlint -W warning "$p" > "$tmp/warn" 2>&1 ||
            { echo "FAIL: mandoc -Tlint warns on $p:"; cat "$tmp/warn"; fail=1; }
    else
        echo "skip: mandoc is not installed; $p not linted"
    fi
done
# somac-mpi takes the options of 'somac tolerance': its OPTIONS name each one
if [ -f "$mpipage" ]; then
    section "$mpipage" ".SH OPTIONS" > "$tmp/sec"
    grep -qx '\.B tolerance' "$mpipage" || { echo "FAIL: $mpipage does not describe tolerance"; fail=1; }
    for o in $("$somac" tolerance --help | grep -oE -- '--[A-Za-z][A-Za-z0-9-]*' | sort -u); do
        grep -qE -- "$o([^A-Za-z0-9-]|\$)" "$tmp/sec" || {
            echo "FAIL: 'somac tolerance --help' lists $o, OPTIONS of $mpipage do not"
            fail=1
        }
    done
fi

[ $fail = 0 ] && echo "man pages: $ncmd subcommands, every --help option, exit codes, keys; render clean"
exit $fail
