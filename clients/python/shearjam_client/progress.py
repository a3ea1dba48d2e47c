"""Percentage and ETA of a campaign while waiting: pure functions of status counts, running
jobs' progress and time stamps, so they can be tested without a clock."""

FINAL = ("done", "failed", "cancelled")
STATUSES = ("queued", "running") + FINAL


def fraction_done(counts, running_progress=()):
    """Finished jobs plus the finished part of running ones, over all jobs (1.0 when none)."""
    total = sum(counts.get(s, 0) for s in STATUSES)
    if total == 0:
        return 1.0
    finished = sum(counts.get(s, 0) for s in FINAL)
    partial = sum(min(1.0, max(0.0, p)) for p in running_progress)
    return min(1.0, (finished + partial) / total)


class Eta:
    """Remaining time from the rate of progress since the first sample (None until it moved)."""

    def __init__(self):
        self.t0 = None
        self.f0 = None

    def update(self, t, fraction):
        if self.t0 is None:
            self.t0, self.f0 = t, fraction
            return None
        moved = fraction - self.f0
        if moved <= 0 or t <= self.t0:
            return None
        return (t - self.t0) * (1.0 - fraction) / moved


def format_seconds(s):
    if s is None:
        return "?"
    s = int(round(s))
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{(s % 3600) // 60:02d}m"


def progress_line(campaign, counts, fraction, eta_seconds):
    """One line: 'demo  42.0%  done=10 running=2 queued=12 failed=1  ETA 3m05s'."""
    shown = " ".join(f"{s}={counts.get(s, 0)}" for s in STATUSES if counts.get(s, 0) or s in ("done", "queued"))
    eta = "done" if fraction >= 1.0 else f"ETA {format_seconds(eta_seconds)}"
    return f"{campaign} {100 * fraction:5.1f}%  {shown}  {eta}"
