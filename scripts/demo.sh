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
build=${SHEARJAM_BUILD_DIR:-build}
url="http://127.0.0.1:$port"

bash scripts/install-deps.sh
bash scripts/setup-web.sh >/dev/null
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHEARJAM_TESTS=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target shearjam-server shearjam-worker shearjam >/dev/null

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

python3 clients/shearjam_campaign.py submit campaigns/demo.json --server "$url" --wait --fit --timeout 1800

echo
echo "Dashboard: $url/   (jobs, traces, collapse plots and fits of campaign 'demo')"
echo "Stop:      kill \$(cat $data/server.pid $data/worker1.pid $data/worker2.pid)"
