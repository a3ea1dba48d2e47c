#!/usr/bin/env bash
# pip-installs clients/python into a fresh venv (Debian's setuptools through
# --system-site-packages, no package index: --no-build-isolation --no-index), then runs the
# installed shearjam-campaign and imports the package from outside the source tree.
# Skips (77) only when the python lacks venv or setuptools (Debian: python3-venv, python3-setuptools).
set -euo pipefail
python=${1:-/usr/bin/python3}
src=$(pwd)
if ! "$python" -c 'import venv, ensurepip, setuptools' 2>/dev/null; then
  echo "SKIP: $python lacks venv, ensurepip or setuptools (apt-get install python3-venv python3-setuptools)"; exit 77
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" -m venv --system-site-packages "$tmp/venv"
# A copy, so the build leaves nothing (build/, *.egg-info) in the checkout.
cp -r "$src/clients/python" "$tmp/src"
"$tmp/venv/bin/pip" install --no-build-isolation --no-index --no-cache-dir --disable-pip-version-check -q "$tmp/src"
cd "$tmp"
"$tmp/venv/bin/shearjam-campaign" --help | grep -q "shearjam-campaign submit CAMPAIGN.json"
"$tmp/venv/bin/shearjam-campaign" submit "$src/campaigns/demo.json" --dry-run >"$tmp/specs.json"
"$tmp/venv/bin/python" - "$tmp/specs.json" <<'PY'
import json, sys
import shearjam_client
assert "/site-packages/" in shearjam_client.__file__, shearjam_client.__file__
specs = json.load(open(sys.argv[1]))
assert len(specs) == 63 and all(s["campaign"] == "demo" for s in specs), len(specs)
assert shearjam_client.Client("127.0.0.1:1").url == "http://127.0.0.1:1"
print("installed", shearjam_client.__version__, "at", shearjam_client.__file__)
PY
