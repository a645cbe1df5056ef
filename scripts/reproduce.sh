#!/bin/sh
# Set up, build, and reproduce the paper's simulation section with the
# built-in SO-MAC design: tables, figures and report.md in OUTDIR.
# Usage: scripts/reproduce.sh [OUTDIR]   (default: out)
set -eu
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc 2>/dev/null || echo 2)" >/dev/null
build/somac reproduce --out "${1:-out}"
