#!/bin/sh
# The library's layering, written once and checked: every source of src/ sits
# in a folder named in LAYERS; a folder may include the private headers of its
# own folder and of the folders before it, never of one after it; no two
# folders include each other; src/ never includes cli/.  Public headers
# ("somac.h", "somac/...") may be included from anywhere.
# Usage: test_layers.sh SRC_DIR
set -u
LAYERS="util io field model solve analysis spring measure"

src=${1:?usage: test_layers.sh SRC_DIR}
cd "$src" || exit 2
files=$(find . -name '*.[ch]' | sed 's|^\./||' | LC_ALL=C sort)
[ -n "$files" ] || { echo "test_layers: no sources under $src"; exit 1; }

# shellcheck disable=SC2086
awk -v layers="$LAYERS" '
BEGIN {
    n = split(layers, L, " ")
    for (i = 1; i <= n; i++) rank[L[i]] = i
    bad = 0
    for (a = 1; a < ARGC; a++) {          # every file, even an empty one
        f = ARGV[a]
        d = f
        sub(/\/.*/, "", d)
        if (f !~ /\//) {
            printf "%s: not in a layer folder (%s)\n", f, layers
            bad = 1
        } else if (!(d in rank)) {
            printf "%s: folder %s/ is not in the layer order (%s)\n", f, d, layers
            bad = 1
        }
    }
}
FNR == 1 {
    folder = FILENAME
    sub(/\/.*/, "", folder)
    if (FILENAME !~ /\// || !(folder in rank))
        folder = ""
}
/^[ \t]*#[ \t]*include[ \t]*"/ {
    inc = $0
    sub(/^[ \t]*#[ \t]*include[ \t]*"/, "", inc)
    sub(/".*/, "", inc)
    if (inc ~ /(^|\/)cli\// || inc ~ /^cli\.h$/ || inc ~ /\.\.\//) {
        if (inc ~ /\.\.\// && inc !~ /cli/)
            printf "%s:%d: #include \"%s\": write paths from src/, not ../\n", FILENAME, FNR, inc
        else
            printf "%s:%d: #include \"%s\": the library does not include cli/\n", FILENAME, FNR, inc
        bad = 1
        next
    }
    if (inc == "somac.h" || inc ~ /^somac\//)
        next                               # public headers
    if (inc !~ /\//)
        next                               # own folder
    to = inc
    sub(/\/.*/, "", to)
    if (folder == "")
        next
    if (!(to in rank)) {
        printf "%s:%d: #include \"%s\": folder %s/ is not in the layer order\n", FILENAME, FNR, inc, to
        bad = 1
        next
    }
    if (to == folder)
        next
    edge[folder, to] = FILENAME ":" FNR
    if (rank[to] > rank[folder]) {
        printf "%s:%d: #include \"%s\": %s/ is below %s/ and may not include it (order: %s)\n",
               FILENAME, FNR, inc, folder, to, layers
        bad = 1
    }
}
END {
    for (i = 1; i <= n; i++)
        for (j = i + 1; j <= n; j++)
            if ((L[i], L[j]) in edge && (L[j], L[i]) in edge) {
                printf "%s/ and %s/ include each other (%s, %s)\n", L[i], L[j],
                       edge[L[i], L[j]], edge[L[j], L[i]]
                bad = 1
            }
    exit bad
}' $files
rc=$?
[ $rc = 0 ] && echo "layering ok: $LAYERS ($(echo "$files" | wc -l) files)"
exit $rc
