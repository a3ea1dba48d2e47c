#!/usr/bin/env bash
# ctest entry of the browser tests: skips (exit 77) only when node or chromium is missing, installs
# the locked npm packages when absent, then runs `node --test` here against the built executables.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
src="$(cd "$here/../.." && pwd)"
export SJ_BINARY_DIR="${SJ_BINARY_DIR:?SJ_BINARY_DIR must name the build directory}"
chromium="${SJ_CHROMIUM:-/usr/bin/chromium}"
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP browser tests: node is not installed (scripts/setup-web.sh installs it)"; exit 77
fi
if [ ! -x "$chromium" ]; then
  echo "SKIP browser tests: no chromium at $chromium (scripts/setup-web.sh installs it, or set SJ_CHROMIUM)"; exit 77
fi
for d in "$src/web-ui" "$here"; do
  if [ ! -d "$d/node_modules" ]; then
    echo "browser tests: installing locked npm packages in $d"
    (cd "$d" && npm ci --no-audit --no-fund)
  fi
done
cd "$here"
# One file at a time (each starts its own server and browser). --test-reporter needs Node >= 18.15;
# Debian 12's own nodejs is 18.19, the machine image's is 20.
reporter=()
node --help 2>/dev/null | grep -q -- '--test-reporter' && reporter=(--test-reporter=spec)
status=0
for f in dashboard.test.js empty_state.test.js token.test.js; do
  node --test "${reporter[@]}" "$f" || status=1
done
exit $status
