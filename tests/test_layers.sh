#!/bin/sh
# The layering, written once and checked.  Every source sits in a folder named
# in its tree's layer order; a folder may include the headers of its own
# folder and of the folders before it, never of one after it; no two folders
# include each other; "../" paths are refused.  src/ never includes cli/, and
# cli/ reaches the library only through its public headers ("somac.h",
# "somac/..."), which anyone may include.
# Usage: test_layers.sh SRC_DIR [CLI_DIR]
set -u
SRC_LAYERS="util io field model solve analysis spring measure push mc nav optimize"
CLI_LAYERS="write . cmd"    # cli/write/ < cli/ (options, JSON) < cli/cmd/

# check TREE_DIR NAME "LAYERS": "." is the tree's top folder.
check() {
    (
    cd "$1" || exit 2
    files=$(find . -name '*.[ch]' | sed 's|^\./||' | LC_ALL=C sort)
    [ -n "$files" ] || { echo "test_layers: no sources under $1"; exit 1; }
    # shellcheck disable=SC2086
    awk -v tree="$2" -v layers="$3" -v list="$(echo $files)" '
    function folder(path,  d) {
        if (path !~ /\//) return "."
        d = path; sub(/\/.*/, "", d); return d
    }
    BEGIN {
        n = split(layers, L, " ")
        for (i = 1; i <= n; i++) rank[L[i]] = i
        nf = split(list, F, " ")
        for (i = 1; i <= nf; i++) {
            have[F[i]] = 1
            if (!(folder(F[i]) in rank)) {
                printf "%s/%s: not in a layer folder (%s: %s)\n", tree, F[i], tree, layers
                bad = 1
            }
        }
    }
    FNR == 1 { here = folder(FILENAME); dir = FILENAME; sub(/[^\/]*$/, "", dir) }
    /^[ \t]*#[ \t]*include[ \t]*"/ {
        inc = $0
        sub(/^[ \t]*#[ \t]*include[ \t]*"/, "", inc)
        sub(/".*/, "", inc)
        where = tree "/" FILENAME ":" FNR ": #include \"" inc "\""
        if (inc ~ /\.\.\//) {
            printf "%s: write paths from %s/, not ../\n", where, tree; bad = 1; next
        }
        if (tree == "src" && (inc ~ /(^|\/)cli(\/|\.h$)/)) {
            printf "%s: the library does not include cli/\n", where; bad = 1; next
        }
        if ((dir inc) in have) path = dir inc          # beside the file
        else if (inc in have) path = inc               # from the tree top
        else if (inc == "somac.h" || inc ~ /^somac\//) next   # public headers
        else {
            printf "%s: not a file of %s/ nor a public header\n", where, tree; bad = 1; next
        }
        to = folder(path)
        if (to == here || !(here in rank) || !(to in rank)) next
        edge[here, to] = tree "/" FILENAME ":" FNR
        if (rank[to] > rank[here]) {
            printf "%s: %s/ is below %s/ and may not include it (%s: %s)\n",
                   where, here, to, tree, layers
            bad = 1
        }
    }
    END {
        for (i = 1; i <= n; i++)
            for (j = i + 1; j <= n; j++)
                if ((L[i], L[j]) in edge && (L[j], L[i]) in edge) {
                    printf "%s/%s and %s/%s include each other (%s, %s)\n", tree, L[i],
                           tree, L[j], edge[L[i], L[j]], edge[L[j], L[i]]
                    bad = 1
                }
        if (!bad) printf "layering ok: %s: %s (%d files)\n", tree, layers, nf
        exit bad
    }' $files
    )
}

src=${1:?usage: test_layers.sh SRC_DIR [CLI_DIR]}
rc=0
check "$src" src "$SRC_LAYERS" || rc=1
if [ $# -ge 2 ]; then
    check "$2" cli "$CLI_LAYERS" || rc=1
fi
exit $rc
