#!/usr/bin/env bash
# A short libFuzzer run of every target in tests/fuzz (or of those named as arguments), each for
# SHEARJAM_FUZZ_SECONDS (default 8) from its seed corpus tests/fuzz/corpus/<target>/. Fails on the
# first crash, sanitizer report, timeout or broken invariant; the input is kept under
# build-sanitize/fuzz/artifacts/. New corpus entries go to build-sanitize/fuzz/corpus/, never into
# the source tree (copy the ones worth keeping by hand). Longer runs: SHEARJAM_FUZZ_SECONDS=600.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SHEARJAM_SANITIZE_BUILD_DIR:-build-sanitize}
logs=$build/logs
mkdir -p "$logs"
phase() { printf 'fuzz: %s (log: %s)\n' "$1" "$2"; }
seconds=${SHEARJAM_FUZZ_SECONDS:-8}
jobs=${SHEARJAM_JOBS:-$(nproc)}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(job_spec points_csv h5_file routes)

phase "configuring $build (clang, ASan + UBSan, libFuzzer targets)" "$logs/configure.log"
bash scripts/configure-sanitize.sh "$build" >"$logs/configure.log" 2>&1 ||
  { tail -40 "$logs/configure.log"; exit 1; }
phase "building ${targets[*]/#/fuzz_} with $jobs jobs" "$logs/build-fuzz.log"
cmake --build "$build" -j"$jobs" --target "${targets[@]/#/fuzz_}" >"$logs/build-fuzz.log" 2>&1 ||
  { grep -E "error|Error" -A5 "$logs/build-fuzz.log" | head -80; exit 1; }

# A small quarantine: fuzz_routes allocates a fresh store per input, and ASan's default 256 MB
# quarantine makes every allocation touch new pages (10x slower). Scratch files go to tmpfs.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:quarantine_size_mb=16}
[ -z "${TMPDIR:-}" ] && [ -w /dev/shm ] && export TMPDIR=/dev/shm
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# A read fault inside libhdf5 itself (tests/fuzz/README.md "Tolerated"): ASan's SEGV report on a
# READ, whose first frame past libc and ASan's interceptors is in libhdf5. libhdf5 follows a
# corrupt file's pointers; that is its defect, and no reader of ours can stop it. Anything else,
# a write fault, a buffer overflow (ours can surface inside libhdf5 too), a leak, fails.
libhdf5_read_fault() {
  grep -q "ERROR: AddressSanitizer: SEGV" "$1" && grep -q "caused by a READ memory access" "$1" &&
    grep -E '^ +#[0-9]+ ' "$1" | grep -v -E 'sysdeps|__interceptor_|libc\.so' | head -1 |
    grep -q 'libhdf5'
}
status=0
for t in "${targets[@]}"; do
  work=$build/fuzz/corpus/$t artifacts=$build/fuzz/artifacts
  mkdir -p "$work" "$artifacts"
  log=$logs/fuzz-$t.log
  phase "fuzzing $t for ${seconds}s" "$log"
  # -timeout: one input taking this long is a finding; -rss_limit_mb: so is using 2 GB. A single
  # huge malloc is not (libhdf5 asks for petabytes on corrupt files and copes with NULL); our own
  # code allocates with operator new, which ASan reports past its 1 TB limit anyway.
  if ! "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -malloc_limit_mb=1048576 \
        -print_final_stats=1 -artifact_prefix="$artifacts/$t-" "$work" "tests/fuzz/corpus/$t" \
        >"$log" 2>&1; then
    if libhdf5_read_fault "$log"; then
      echo "fuzz: $t: a read fault inside libhdf5 (its defect, tolerated: tests/fuzz/README.md);" \
        "the input is in $artifacts/"
      grep -E "SUMMARY|#2 " "$log" | head -2
      continue
    fi
    echo "fuzz: $t FAILED; the input is in $artifacts/ (reproduce: $build/tests/fuzz/fuzz_$t FILE)"
    grep -E "ERROR|invariant|SUMMARY|runtime error" "$log" | head -20 || tail -30 "$log"
    status=1
    continue
  fi
  grep -E "^stat::number_of_executed_units" "$log" | sed "s/^/fuzz: $t /" || true
done
exit $status
