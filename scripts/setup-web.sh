#!/usr/bin/env bash
# Sets up the dashboard and its browser tests: Debian chromium and node/npm only if missing, then
# the locked npm packages (npm ci) in web-ui/ and tests/browser/. Not needed to build or run workers.
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
[ -x /usr/bin/chromium ] || need+=(chromium)
command -v node >/dev/null 2>&1 || need+=(nodejs)
command -v npm >/dev/null 2>&1 || need+=(npm)
if [ ${#need[@]} -gt 0 ]; then
  if [ "$(id -u)" != 0 ]; then
    echo "setup-web: missing ${need[*]}; run as root or install them" >&2; exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${need[@]}" >/dev/null
fi
for d in web-ui tests/browser; do
  (cd "$d" && npm ci --no-audit --no-fund)
done
echo "setup-web: chromium $(/usr/bin/chromium --version 2>/dev/null | awk '{print $2}'), node $(node --version); npm packages installed"
