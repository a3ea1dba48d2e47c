#!/usr/bin/env bash
# The unit tests (ctest label "unit") in a clang ASan + UBSan build, stopping at the first report.
# Its build directory build-sanitize/ (SHEARJAM_SANITIZE_BUILD_DIR) is shared with
# scripts/fuzz.sh: the same configuration also builds the libFuzzer targets, so CI compiles the
# project once for both. Extra arguments go to ctest. Prints one line per phase and its log.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SHEARJAM_SANITIZE_BUILD_DIR:-build-sanitize}
logs=$build/logs
mkdir -p "$logs"
phase() { printf 'sanitize: %s (log: %s)\n' "$1" "$2"; }
jobs=${SHEARJAM_JOBS:-$(nproc)}

phase "configuring $build (clang, ASan + UBSan, libFuzzer targets)" "$logs/configure.log"
bash scripts/configure-sanitize.sh "$build" >"$logs/configure.log" 2>&1 ||
  { tail -40 "$logs/configure.log"; exit 1; }
phase "building the unit tests with $jobs jobs" "$logs/build-unit.log"
cmake --build "$build" -j"$jobs" --target sj_unit_tests >"$logs/build-unit.log" 2>&1 ||
  { grep -E "error|Error" -A5 "$logs/build-unit.log" | head -80; exit 1; }

# halt_on_error: the first report fails the test, and UBSan's are errors, not warnings.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}
# libhdf5's own leaks on corrupt files are not ours (tests/sanitize/lsan.supp says why).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/sanitize/lsan.supp:print_suppressions=0}
# The fits' statistical calibrations (hundreds of noise seeds through the same code, 30 s each in
# Release, 1-5 min each here) stay in the Release suite; their code paths are covered here by the
# single-fit tests. SHEARJAM_SANITIZE_ALL=1 runs them too.
slow='ErrorsAreCalibratedOverNoiseSeeds|CleanDataIsRarelyFlagged|CorrectionsToScalingRemoveTheBias'
slow+='|CorrelatedSAndPWithTheirCovariance|BootstrapResamplesSeedsAndIsReproducible'
slow+='|OutputIsDeterministicAndEqualsTheLibrary|QualityStabilityAndProfileFields'
exclude=()
[ "${SHEARJAM_SANITIZE_ALL:-0}" = 1 ] || exclude=(-E "$slow")
phase "running the unit tests under ASan + UBSan" "stdout"
ctest --test-dir "$build" --output-on-failure --no-tests=error -j"$jobs" -L '^unit$' "${exclude[@]}" "$@"
