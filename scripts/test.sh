#!/usr/bin/env bash
# The README's test command: install dependencies, build everything with the tests on, run the
# whole suite. It configures its own build directory with SHEARJAM_TESTS=ON whatever another
# command configured before, and ctest fails when it finds no test.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SHEARJAM_TEST_BUILD_DIR:-build-test}
logs=$build/logs
mkdir -p "$logs"
phase() { printf 'test: %s (log: %s)\n' "$1" "$2"; }

phase "installing Debian packages" "$logs/install-deps.log"
bash scripts/install-deps.sh >"$logs/install-deps.log" 2>&1 || { tail -20 "$logs/install-deps.log"; exit 1; }
phase "setting up chromium and the npm packages for the browser tests" "$logs/setup-web.log"
bash scripts/setup-web.sh >"$logs/setup-web.log" 2>&1 || { tail -20 "$logs/setup-web.log"; exit 1; }
phase "configuring $build (tests on)" "$logs/configure.log"
# ccache when the machine has it (rebuilds of an unchanged tree are then cheap); none on a fresh one.
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHEARJAM_WERROR=ON -DSHEARJAM_TESTS=ON "${launcher[@]}" \
  >"$logs/configure.log" 2>&1 || { tail -40 "$logs/configure.log"; exit 1; }
phase "building with $(nproc) jobs" "$logs/build.log"
cmake --build "$build" -j"$(nproc)" >"$logs/build.log" 2>&1 || { grep -E "error|Error" -A5 "$logs/build.log" | head -80; exit 1; }
phase "running the suite" "stdout"
ctest --test-dir "$build" --output-on-failure --no-tests=error -j"$(nproc)" "$@"
phase "unit tests under ASan + UBSan in build-sanitize (scripts/sanitize.sh)" "$logs/sanitize.log"
bash scripts/sanitize.sh >"$logs/sanitize.log" 2>&1 || { tail -40 "$logs/sanitize.log"; exit 1; }
phase "a few seconds of each libFuzzer target (scripts/fuzz.sh)" "$logs/fuzz.log"
bash scripts/fuzz.sh >"$logs/fuzz.log" 2>&1 || { tail -40 "$logs/fuzz.log"; exit 1; }
