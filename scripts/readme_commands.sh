#!/usr/bin/env bash
# Prints the README's set-up commands, one per line, exactly as a newcomer would copy them: the
# lines of the sh block under "## The two commands", comments stripped. Used by .ci/run (which
# runs them in order) and by the readme_commands test (which checks there are exactly two).
set -euo pipefail
readme=${1:-"$(dirname "$0")/../README.md"}
awk '/^## The two commands/ {sec = 1; next}
     sec && /^## / {exit}
     sec && /^```sh/ {blk = 1; next}
     blk && /^```/ {exit}
     blk { sub(/[[:space:]]*#.*/, ""); if ($0 != "") print }' "$readme"
