#!/bin/sh
# Bench of the browser build (issue 17), on this machine, in one run:
#   1. the t = 6 advancement stage solve and the forward shape: bench/bench.c
#      built natively (build/somac_bench) and to wasm (build-web/
#      somac_bench_wasm.js, run by node), alternated ROUNDS times; medians of
#      the per-round medians, and the wasm/native ratio per round;
#   2. the page: slider move -> shape solved and SVG rebuilt -> next frame, in
#      headless Chromium (web/test/browser_test.js --bench).
#   sh web/bench.sh [BUILD] [WEBBUILD] [ROUNDS]
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
wbuild=${2:-$root/build-web}
rounds=${3:-7}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
i=0
while [ "$i" -lt "$rounds" ]; do
    "$build/somac_bench" --repeat 31 >"$tmp/n"
    node "$wbuild/somac_bench_wasm.js" --repeat 31 >"$tmp/w"
    for what in "stage solve t = 6" "forward shape t = 6" "design + 19 gammas"; do
        n=$(grep "$what" "$tmp/n" | sed 's/.*  *\([0-9.]*\) us.*/\1/')
        w=$(grep "$what" "$tmp/w" | sed 's/.*  *\([0-9.]*\) us.*/\1/')
        echo "$what|$n|$w" >>"$tmp/all"
    done
    i=$((i + 1))
done
awk -F'|' '
function med(a, n,   i, j, t) { for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2 }
{ k = $1; c[k]++; N[k, c[k]] = $2; W[k, c[k]] = $3; R[k, c[k]] = $3 / $2; if (!(k in seen)) { seen[k] = 1; order[++no] = k } }
END { for (o = 1; o <= no; o++) { k = order[o]; n = c[k]
        for (i = 1; i <= n; i++) { a[i] = N[k, i]; b[i] = W[k, i]; r[i] = R[k, i] }
        printf "%-22s native %9.3f us   wasm %9.3f us   wasm/native %.2f (median of %d rounds)\n", k, med(a, n), med(b, n), med(r, n), n } }' "$tmp/all"
if [ -d "$root/web/test/node_modules/puppeteer-core" ] && [ -f "$root/web/dist/index.html" ]; then
    node "$root/web/test/browser_test.js" --somac "$build/somac" --dist "$root/web/dist" --bench
else
    echo "page timing skipped: build web/dist (scripts/build_web.sh) and npm ci in web/test first"
fi
