#!/usr/bin/env bash
# The README's main job: install, build, start a server and two workers on this machine, run the
# small demo campaign (campaigns/demo.json), fit it, and say where the dashboard is. The server
# and workers keep running afterwards so the dashboard can be looked at; the script prints how to
# stop them. Re-running reuses finished jobs (the campaign is deduplicated by the server).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
port=${SHEARJAM_PORT:-8080}
data=${SHEARJAM_DATA:-$root/shearjam-data}
# Its own build directory: the test command's (build-test) keeps its tests configured.
build=${SHEARJAM_BUILD_DIR:-build-demo}
url="http://127.0.0.1:$port"
logs=$build/logs
mkdir -p "$logs"
phase() { printf 'demo: %s (log: %s)\n' "$1" "$2"; }

phase "installing Debian packages" "$logs/install-deps.log"
# The dashboard needs only its npm bundle (no browser): node + npm, then npm ci in web-ui/.
SHEARJAM_WITH_NODE=1 bash scripts/install-deps.sh >"$logs/install-deps.log" 2>&1 ||
  { tail -20 "$logs/install-deps.log"; exit 1; }
phase "installing the dashboard's npm packages" "$logs/npm.log"
(cd web-ui && npm ci --no-audit --no-fund) >"$logs/npm.log" 2>&1 || { tail -20 "$logs/npm.log"; exit 1; }
phase "configuring and building $build" "$logs/build.log"
{ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHEARJAM_TESTS=OFF -DSHEARJAM_BENCH=OFF &&
  cmake --build "$build" -j"$(nproc)" --target shearjam-server shearjam-worker shearjam; } \
  >"$logs/build.log" 2>&1 || { grep -E "error|Error" -A5 "$logs/build.log" | head -60; exit 1; }

if curl -fsS "$url/api/health" >/dev/null 2>&1; then
  echo "demo: a server already answers at $url; using it"
else
  mkdir -p "$data"
  nohup "$build/server/shearjam-server" --port "$port" --data "$data" >"$data/server.log" 2>&1 &
  echo $! >"$data/server.pid"
  for _ in $(seq 50); do curl -fsS "$url/api/health" >/dev/null 2>&1 && break; sleep 0.2; done
  curl -fsS "$url/api/health" >/dev/null || { echo "demo: server did not start, see $data/server.log" >&2; exit 1; }
  for w in 1 2; do
    nohup "$build/worker/shearjam-worker" --server "$url" --threads 1 >"$data/worker$w.log" 2>&1 &
    echo $! >"$data/worker$w.pid"
  done
  echo "demo: server (pid $(cat "$data/server.pid")) and 2 workers started, data in $data"
fi

phase "submitting campaigns/demo.json and waiting for it (a few minutes on 2 cores)" "stdout"
# The campaign client (clients/python, docs/client.md) in place; it exits 2 when jobs failed.
status=0
PYTHONPATH=clients/python python3 -m shearjam_client submit campaigns/demo.json --server "$url" --wait --fit \
  --timeout 1800 || status=$?

echo
echo "Dashboard: $url/   (jobs, traces, collapse plots and fits of campaign 'demo')"
echo "Stop:      kill \$(cat $data/server.pid $data/worker1.pid $data/worker2.pid)"
exit $status
