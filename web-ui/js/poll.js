// Live updates by polling: a self-rescheduling loop (never overlapping requests) that a view stops
// on leave. Polling rather than SSE because the API of spec/interfaces.md is plain JSON GETs.

export function startPolling(fn, intervalMs) {
  let stopped = false;
  let timer = null;
  async function tick() {
    if (stopped) return;
    let again = true;
    try {
      again = (await fn()) !== false;
    } finally {
      if (!stopped && again) timer = setTimeout(tick, intervalMs);
    }
  }
  tick();
  return () => {
    stopped = true;
    clearTimeout(timer);
  };
}
