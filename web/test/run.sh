#!/bin/sh
# The explorer's browser tests (ctest web_browser): build the page with
# Emscripten, install puppeteer-core from package-lock.json, and drive the
# system Chromium headless against the native somac.
#   sh web/test/run.sh SOMAC DISTDIR
# Exit 77 (ctest: skipped) with the reason when emcc, chromium, node or npm
# is missing.
set -eu
for tool in emcc chromium node npm; do
    if ! command -v "$tool" >/dev/null 2>&1; then
        echo "web_browser: SKIPPED: $tool not found (sh scripts/setup.sh installs emscripten, chromium, nodejs, npm)"
        exit 77
    fi
done
somac=$1
dist=$2
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
start=$(date +%s)
# one wasm build tree shared by the -Werror and the sanitizer runs
SOMAC_WEB_BUILD=${SOMAC_WEB_BUILD:-$root/build-web} sh "$root/scripts/build_web.sh" "$dist"
if [ ! -d "$here/node_modules/puppeteer-core" ]; then
    (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
fi
chromium_bin=$(command -v chromium)
node "$here/browser_test.js" --somac "$somac" --dist "$dist" --chromium "$chromium_bin"
echo "web_browser: $(($(date +%s) - start)) s"
