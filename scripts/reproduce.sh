#!/bin/sh
# Set up, build, and reproduce the paper with the built-in SO-MAC design.
# Usage: scripts/reproduce.sh [OUTDIR]
set -eu
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" >/dev/null
build/somac design
echo
build/somac advance --gamma 180deg
