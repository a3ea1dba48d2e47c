#!/usr/bin/env bash
# Configures BUILD_DIR (default build-sanitize) for scripts/sanitize.sh and scripts/fuzz.sh:
# clang, ASan + UBSan + libFuzzer instrumentation, tests on, benchmarks off, -O1 with asserts on, line tables only (enough for sanitizer reports, and a faster build).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" \
  -DSHEARJAM_TESTS=ON -DSHEARJAM_BENCH=OFF -DSHEARJAM_FUZZ=ON "${launcher[@]}"
