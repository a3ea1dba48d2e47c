#!/bin/sh
# Worker container entry: waits until the server answers /api/health, then works its queue with
# `shearjam-worker serve`. Settings from the environment; extra arguments are passed through.
#   SHEARJAM_SERVER (http://server:8080)  SHEARJAM_TOKEN_FILE (unset)  SHEARJAM_THREADS (unset: the
#   worker takes the container's cgroup CPU quota, docs/cluster.md)
#   SHEARJAM_WAIT_SECONDS (300): give up, exit 1, and let the restart policy retry.
set -eu
server=${SHEARJAM_SERVER:-http://server:8080}
wait_s=${SHEARJAM_WAIT_SECONDS:-300}

waited=0
until curl -fsS --max-time 5 "$server/api/health" >/dev/null 2>&1; do
  if [ "$waited" -ge "$wait_s" ]; then
    echo "entrypoint-worker: $server/api/health did not answer within ${wait_s}s" >&2
    exit 1
  fi
  sleep 2
  waited=$((waited + 2))
done
echo "entrypoint-worker: $server is up; starting worker" >&2

set -- --server "$server" "$@"
if [ -n "${SHEARJAM_THREADS:-}" ]; then
  set -- "$@" --threads "$SHEARJAM_THREADS"
fi
if [ -n "${SHEARJAM_TOKEN_FILE:-}" ]; then
  set -- "$@" --token-file "$SHEARJAM_TOKEN_FILE"
fi
exec shearjam-worker serve "$@"
