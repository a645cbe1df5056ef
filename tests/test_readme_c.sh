#!/bin/sh
# The README's C programs against the installed library (issue 12, item 10):
# install the build into a temporary prefix, extract every ```c block of the
# README, compile each with -std=c11 -Wall -Wextra -Werror through
# pkg-config, and run it against the installed shared library (exit 0).
# Usage: test_readme_c.sh BUILD_DIR README CC [EXTRA_CFLAGS]
set -u
build=$1 readme=$2 cc=$3 extra=${4:-}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1 || {
    echo "cmake --install failed:"; cat "$tmp/install.log"; exit 1; }
pc=$(dirname "$(find "$tmp/prefix" -name somac.pc | head -1)")
[ -f "$pc/somac.pc" ] || { echo "no somac.pc installed"; exit 1; }
libdir=$(PKG_CONFIG_PATH=$pc pkg-config --variable=libdir somac)
# every ```c ... ``` block into its own file
awk -v dir="$tmp" '
    /^```c[ \t]*$/ { n++; f = sprintf("%s/snippet%d.c", dir, n); inblock = 1; next }
    /^```/ && inblock { inblock = 0; close(f); next }
    inblock { print > f }
    END { if (inblock) { print "unterminated ```c block" > "/dev/stderr"; exit 1 } }
' "$readme" || exit 1
n=0 fail=0
for src in "$tmp"/snippet*.c; do
    [ -f "$src" ] || continue
    n=$((n + 1))
    exe=${src%.c}
    # shellcheck disable=SC2046,SC2086
    if ! $cc -std=c11 -Wall -Wextra -Werror $extra "$src" -o "$exe" \
            $(PKG_CONFIG_PATH=$pc pkg-config --cflags --libs somac) 2>"$exe.err"; then
        echo "FAIL: README C block $n does not compile:"; sed 's/^/    | /' "$exe.err"
        fail=$((fail + 1)); continue
    fi
    # it must run against the installed shared library, not the build tree
    if ! LD_LIBRARY_PATH=$libdir "$exe" >"$exe.out" 2>&1; then
        echo "FAIL: README C block $n exits non-zero:"; sed 's/^/    | /' "$exe.out"
        fail=$((fail + 1)); continue
    fi
    if ! LD_LIBRARY_PATH=$libdir ldd "$exe" | grep -q "$libdir/libsomac.so"; then
        echo "FAIL: README C block $n is not linked against $libdir/libsomac.so"
        fail=$((fail + 1)); continue
    fi
    echo "README C block $n: ok ($(head -1 "$exe.out"))"
done
[ $n -gt 0 ] || { echo "no \`\`\`c block in $readme"; exit 1; }
echo "readme: $n C blocks, $fail failed"
[ $fail -eq 0 ]
