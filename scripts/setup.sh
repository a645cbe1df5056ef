#!/bin/sh
# Install the Debian 12 packages somac needs (as root, or through sudo).
set -eu
pkgs="build-essential cmake pkg-config libgsl-dev libjansson-dev libinih-dev check jq gnuplot-nox clang libclang-rt-14-dev libomp-dev python3-dev python3-numpy python3-pytest python3-matplotlib libnlopt-dev python3-scipy"
# the browser explorer (web/, ctest web_browser): Emscripten, Chromium, node;
# npm only when no npm is on PATH (a node from elsewhere brings its own)
pkgs="$pkgs emscripten chromium nodejs"
command -v npm >/dev/null 2>&1 || pkgs="$pkgs npm"
# the tolerance study (issue 14): Random123 (header-only RNG), Open MPI for somac-mpi
pkgs="$pkgs librandom123-dev libopenmpi-dev openmpi-bin"
# bronchoscopic navigation (issue 11): stb_image_write for the endoscope frames
pkgs="$pkgs libstb-dev"
# the man pages are rendered and linted by ctest test_manpage
pkgs="$pkgs groff-base mandoc"
# figures drawn in process (issue 12, 15): cairo (SVG, PDF), libdeflate (PNG checksums), DejaVu Sans
pkgs="$pkgs libcairo2-dev libdeflate-dev fonts-dejavu-core"
missing=""
for p in $pkgs; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "setup: installing$missing" >&2
if [ "$(id -u)" = 0 ]; then as_root=""; else as_root="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$as_root apt-get update -qq
# shellcheck disable=SC2086
$as_root apt-get install -y -qq --no-install-recommends $missing >/dev/null
