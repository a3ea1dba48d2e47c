"""Client(url, token): the shearjam REST API (docs/service.md) as Python calls."""
import json
import os
import sys
import time

from . import campaign as campaign_files
from .errors import BadRequest, Conflict, ShearjamError, UnexpectedReply, WaitTimeout
from .progress import STATUSES, Eta, fraction_done, progress_line
from .records import Records
from .transport import Transport

_PAGE = 1000  # jobs per GET /api/jobs page (the server allows up to 10000)


class Client:
    def __init__(self, url="http://127.0.0.1:8080", token=None, timeout=60.0, retries=6, backoff=0.5,
                 on_retry=None):
        """url: the server; token: the bearer token for writes (None when the server has none).
        Connection failures are retried `retries` times with backoff doubling from `backoff` s."""
        self.http = Transport(url, token, timeout=timeout, retries=retries, backoff=backoff, on_retry=on_retry)

    @classmethod
    def from_env(cls, url=None, token_file=None, **kw):
        """Server from SHEARJAM_SERVER, token from the file SHEARJAM_TOKEN_FILE names (arguments win)."""
        url = url or os.environ.get("SHEARJAM_SERVER") or "http://127.0.0.1:8080"
        token_file = token_file or os.environ.get("SHEARJAM_TOKEN_FILE")
        return cls(url, read_token(token_file) if token_file else None, **kw)

    @property
    def url(self):
        return self.http.url

    def health(self):
        return self.http.request("GET", "/api/health")

    # ---- jobs -----------------------------------------------------------------------------

    def submit(self, campaign_or_specs, priority=None, batch=5000):
        """Submits a campaign (a dict in the campaign file format, or the path of such a file), a
        list of specs, or one spec. Returns {"campaign", "jobs": [{"id","status","duplicate"}],
        "new", "duplicates"}. The server deduplicates, so a re-submission runs nothing twice.
        priority (or the campaign's "priority") is sent as {"jobs": [...], "priority": P}."""
        name = None
        if isinstance(campaign_or_specs, (str, os.PathLike)):
            campaign_or_specs = campaign_files.load(campaign_or_specs)
        if isinstance(campaign_or_specs, dict) and "campaign" in campaign_or_specs and (
                "sweeps" in campaign_or_specs or "defaults" in campaign_or_specs):
            name = campaign_or_specs["campaign"]
            if priority is None:
                priority = campaign_or_specs.get("priority")
            specs = campaign_files.expand(campaign_or_specs)
        elif isinstance(campaign_or_specs, dict):
            specs = [campaign_or_specs]
        else:
            specs = list(campaign_or_specs)
        if not specs:
            raise ShearjamError("nothing to submit: no specs")
        jobs = []
        for start in range(0, len(specs), batch):
            body = {"jobs": specs[start:start + batch]}
            if priority is not None:
                body["priority"] = priority
            reply = self.http.request("POST", "/api/jobs", body, idempotent=True)
            jobs.extend(_field(reply, "jobs", list, "POST /api/jobs"))
        dup = sum(1 for j in jobs if j.get("duplicate"))
        return {"campaign": name, "jobs": jobs, "new": len(jobs) - dup, "duplicates": dup}

    def job(self, job_id):
        """One job record (spec, status, attempts, running averages, result summary)."""
        return self.http.request("GET", f"/api/jobs/{int(job_id)}")

    def jobs(self, campaign=None, status=None, limit=None, **filters):
        """Job records matching the filters of GET /api/jobs (campaign, status, since: updated
        after this server time), in id order, all pages (or the first `limit`)."""
        out = Records()
        offset = 0
        while True:
            page = _PAGE if limit is None else min(_PAGE, limit - len(out))
            if page <= 0:
                return out
            reply = self.http.request("GET", "/api/jobs", query={
                **filters, "campaign": campaign, "status": status, "limit": page, "offset": offset})
            got = _field(reply, "jobs", list, "GET /api/jobs")
            out.extend(got)
            offset += len(got)
            if not got or offset >= reply.get("total", 0):
                return out

    def counts(self, campaign=None):
        """{status: number of jobs} of a campaign (or of all jobs)."""
        return {s: _field(self.http.request("GET", "/api/jobs", query={
            "campaign": campaign, "status": s, "limit": 1}), "total", int, "GET /api/jobs") for s in STATUSES}

    def series(self, job_id):
        return Records(_field(self.http.request("GET", f"/api/jobs/{int(job_id)}/series"), "series", list,
                              "GET /api/jobs/{id}/series"))

    def result_h5(self, job_id, path):
        """Downloads a done job's HDF5 result to `path`."""
        data = self.http.request("GET", f"/api/jobs/{int(job_id)}/result.h5", raw=True)
        with open(path, "wb") as f:
            f.write(data)
        return path

    def wait(self, campaign, progress=True, timeout=None, poll=2.0, out=None):
        """Polls until no job of the campaign is queued or running; returns the status counts.
        progress=True prints a percentage and ETA line to stderr whenever it changes (a callable
        receives the line instead). Failed jobs do not raise: look at counts["failed"]."""
        eta = Eta()
        start = time.monotonic()
        last = None
        out = out or sys.stderr
        while True:
            counts = self.counts(campaign)
            running = [j.get("progress", 0) or 0 for j in self.jobs(campaign, status="running")] \
                if counts["running"] else []
            now = time.monotonic()
            fraction = fraction_done(counts, running)
            line = progress_line(campaign, counts, fraction, eta.update(now, fraction))
            if progress and line != last:
                if callable(progress):
                    progress(line)
                else:
                    print(line, file=out, flush=True)
                last = line
            if counts["queued"] == 0 and counts["running"] == 0:
                return counts
            if timeout is not None and now - start > timeout:
                raise WaitTimeout(campaign, timeout, counts)
            time.sleep(poll)

    def cancel(self, target):
        """Cancels a job (an id), several (a list of ids), or every queued and running job of a
        campaign (a name). Returns the {"id","status"} replies. Cancelling a finished job by id
        raises Conflict; a campaign's jobs that finish meanwhile are skipped."""
        return self._each(target, ("queued", "running"), "cancel")

    def retry(self, target):
        """Puts failed or cancelled jobs back to the queue with their attempts reset (POST
        /api/jobs/{id}/requeue): a job id, a list of ids, or a campaign name (its failed jobs;
        cancelled ones only by id). Raises Conflict for a job by id that is neither."""
        return self._each(target, ("failed",), "requeue")

    def _each(self, target, campaign_statuses, action):
        if isinstance(target, str):
            ids = [j["id"] for s in campaign_statuses for j in self.jobs(target, status=s)]
            skip_conflicts = True
        else:
            ids = [target] if isinstance(target, int) else list(target)
            skip_conflicts = False
        out = []
        for job_id in sorted(ids):
            try:
                out.append(self.http.request("POST", f"/api/jobs/{int(job_id)}/{action}"))
            except Conflict:
                if not skip_conflicts:
                    raise
        return out

    # ---- points and fits ------------------------------------------------------------------

    def points(self, campaign, method=None, mu=None, protocol=None):
        """State points averaged over seeds (GET /api/points) as a list of dicts, one per
        (protocol, phi, gamma_dot, mu, N); .to_dataframe() when pandas is installed."""
        reply = self.http.request("GET", "/api/points", query={
            "campaign": campaign, "method": method, "mu": mu, "protocol": protocol})
        rows = _field(reply, "points", list, "GET /api/points")
        return Records(rows)

    def points_csv(self, campaign, method=None, mu=None, protocol=None, per_seed=False):
        """The same points as the POINTS.csv text `shearjam fit` reads."""
        return self.http.request("GET", "/api/points", query={
            "campaign": campaign, "method": method, "mu": mu, "protocol": protocol, "format": "csv",
            "per": "seed" if per_seed else None}, raw=True).decode()

    def fits(self, campaign):
        """{"campaign", "fits": latest of each kind, "auto": [...], "user": [...]} (GET /api/fits)."""
        reply = self.http.request("GET", "/api/fits", query={"campaign": campaign})
        for key in ("fits", "auto", "user"):
            _field(reply, key, list, "GET /api/fits")
        return reply

    def fit(self, campaign, model, case=None, wait=True, timeout=3600.0, poll=1.0, **options):
        """Runs a fit (POST /api/fits) and returns its stored record. Options are the request's
        fields (phi_range, gamma_dot_range, phi_J, protocol, bootstrap, corrections, omega). A
        bootstrap runs as a server task: polled here until done (wait=False returns the task)."""
        body = {"model": model, "campaign": campaign, **options}
        if case is not None:
            body["case"] = case
        rec = self.http.request("POST", "/api/fits", body)
        if "task" not in rec:
            return rec
        if not wait:
            return rec
        deadline = time.monotonic() + timeout
        while True:
            task = self.http.request("GET", _field(rec, "poll", str, "POST /api/fits"))
            if task.get("status") == "done":
                return task["fit"]
            if task.get("status") == "failed":
                err = task.get("error") or {}
                raise BadRequest(400, f"fit task {task.get('id')}: {err.get('message')}", err.get("field"),
                                 "POST", "/api/fits")
            if time.monotonic() > deadline:
                raise WaitTimeout(f"fit task {rec['task']}", timeout, {"status": task.get("status")})
            time.sleep(poll)

    def fit_models(self):
        return _field(self.http.request("GET", "/api/fit-models"), "models", list, "GET /api/fit-models")


def read_token(path):
    try:
        with open(path) as f:
            return f.read().strip()
    except OSError as e:
        raise ShearjamError(f"token file {path}: {e.strerror}") from None


def _field(reply, key, kind, what):
    if not isinstance(reply, dict) or key not in reply or not isinstance(reply[key], kind) \
            or (kind is int and isinstance(reply[key], bool)):
        raise UnexpectedReply(f"{what}: reply has no {kind.__name__} field {key!r}: {json.dumps(reply)[:200]}")
    return reply[key]
