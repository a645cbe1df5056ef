#!/bin/sh
# Build the browser explorer: libsomac compiled to WebAssembly with Debian's
# Emscripten (package emscripten), then the static page into web/dist/ (or DIR).
#   sh scripts/build_web.sh [DIR]      (build tree: $SOMAC_WEB_BUILD, default build-web/)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/web/dist}
build=${SOMAC_WEB_BUILD:-$root/build-web}
if ! command -v emcc >/dev/null 2>&1; then
    echo "build_web: emcc not found (Debian: apt-get install emscripten)" >&2
    exit 1
fi
# Debian's emcc runs JavaScript tools that need Debian's node modules, and
# the node on PATH may be another one.
export NODE_PATH="/usr/share/nodejs${NODE_PATH:+:$NODE_PATH}"
emcmake cmake -S "$root" -B "$build" -DSOMAC_WASM=ON -DSOMAC_TESTS=OFF \
    -DSOMAC_WERROR=ON -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2 >/dev/null
# stage, then replace DIR whole
mkdir -p "$(dirname "$out")"
tmp=$(mktemp -d "$(dirname "$out")/.dist.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
for f in index.html app.js somac.js style.css design.js; do
    cp "$root/web/$f" "$tmp/$f"
done
cp "$build/somac_wasm.js" "$tmp/somac_wasm.js"
chmod 755 "$tmp"
rm -rf "$out.old"
[ -d "$out" ] && mv "$out" "$out.old"
mv "$tmp" "$out"
rm -rf "$out.old"
trap - EXIT INT TERM
echo "build_web: $out"
