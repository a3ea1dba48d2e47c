#!/usr/bin/env bash
# Reads a ctest log on stdin and prints how many tests ran (ctest's "out of N" summary line); exits 1
# when none ran (no summary, "No tests were found", or N = 0). The guard against a test command that
# passes while testing nothing.
set -uo pipefail
log=$(cat)
if grep -q "No tests were found" <<<"$log"; then echo 0; exit 1; fi
n=$(grep -oE "tests failed out of [0-9]+" <<<"$log" | tail -1 | grep -oE "[0-9]+$")
echo "${n:-0}"
[ "${n:-0}" -gt 0 ]
