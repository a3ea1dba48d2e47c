#!/usr/bin/env python3
"""Submit a campaign (a sweep of job specs) to a shearjam server, wait for it, fit it.

Re-running never duplicates work: the server deduplicates by the canonical job key, so a second
`submit` of the same campaign answers every job with duplicate = true and runs nothing new.

  shearjam_campaign.py submit CAMPAIGN.json [--server URL] [--token-file F] [--wait] [--fit]
                              [--timeout S] [--dry-run]
  shearjam_campaign.py status CAMPAIGN.json [--server URL]

CAMPAIGN.json: {"campaign": NAME, "defaults": {spec fields}, "sweeps": [{field: value or [values]}],
"fits": [{"model": ..., "case": ..., "bootstrap": n, "protocol": id}]} (any POST /api/fits fields;
a fit with a bootstrap runs as a server task, polled here until done). Each sweep is the cartesian product of its list-valued
fields, on top of "defaults". Only the Python standard library is used.
"""
import argparse, itertools, json, sys, time, urllib.error, urllib.request


def expand(campaign):
    name = campaign["campaign"]
    base = dict(campaign.get("defaults", {}))
    specs = []
    for sweep in campaign.get("sweeps", [{}]):
        fixed = {k: v for k, v in sweep.items() if not isinstance(v, list)}
        lists = [(k, v) for k, v in sweep.items() if isinstance(v, list)]
        for combo in itertools.product(*[v for _, v in lists]):
            spec = dict(base)
            spec.update(fixed)
            spec.update({k: val for (k, _), val in zip(lists, combo)})
            spec["campaign"] = name
            specs.append(spec)
    return specs


class ApiError(Exception):
    pass


class Api:
    def __init__(self, server, token):
        self.server = server.rstrip("/")
        self.token = token

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.server + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        try:
            with urllib.request.urlopen(req, timeout=60) as r:
                raw = r.read()
                return json.loads(raw) if raw else {}
        except urllib.error.HTTPError as e:
            try:
                err = json.loads(e.read())
            except ValueError:
                err = {"error": e.reason}
            field = f" (field {err['field']})" if err.get("field") else ""
            raise ApiError(f"{method} {path}: HTTP {e.code}: {err.get('error')}{field}")
        except urllib.error.URLError as e:
            sys.exit(f"shearjam_campaign: cannot reach {self.server}: {e.reason}")


def counts(api, name):
    out = {}
    for status in ("queued", "running", "done", "failed", "cancelled"):
        out[status] = api.call("GET", f"/api/jobs?campaign={name}&status={status}&limit=1")["total"]
    return out


def wait(api, name, timeout):
    deadline = time.time() + timeout
    last = None
    while True:
        c = counts(api, name)
        line = " ".join(f"{k}={v}" for k, v in c.items())
        if line != last:
            print(f"  {time.strftime('%H:%M:%S')} {line}", flush=True)
            last = line
        if c["queued"] == 0 and c["running"] == 0:
            return c
        if time.time() > deadline:
            sys.exit(f"shearjam_campaign: campaign {name} not finished after {timeout} s ({line})")
        time.sleep(2)


def post_fit(api, body, timeout=3600):
    """POST /api/fits; a fit with a bootstrap answers 202 with a task to poll until it is done."""
    rec = api.call("POST", "/api/fits", body)
    if "task" not in rec:
        return rec
    deadline = time.time() + timeout
    while True:
        task = api.call("GET", rec["poll"])
        if task["status"] == "done":
            return task["fit"]
        if task["status"] == "failed":
            err = task.get("error", {})
            field = f" (field {err['field']})" if err.get("field") else ""
            raise ApiError(f"fit task {task['id']}: {err.get('message')}{field}")
        if time.time() > deadline:
            raise ApiError(f"fit task {task['id']} still {task['status']} after {timeout} s")
        time.sleep(1)


def fit(api, name, fits):
    for f in fits:
        body = dict(f)
        body["campaign"] = name
        try:
            rec = post_fit(api, body)
        except ApiError as e:  # one impossible fit (e.g. case A before phi_J exists) is no reason to stop
            print(f"  fit {f['model']}{'/' + f['case'] if f.get('case') else ''}: not made: {e}")
            continue
        res = rec.get("result", rec)
        label = res.get("model", f["model"]) + (f"/{res['case']}" if res.get("case") else "")
        st = res.get("stability") or {}
        if not st:
            stability = "stability: not scanned"
        elif st.get("unstable"):
            stability = f"stability: UNSTABLE (moved: {', '.join(st.get('moved', []))})"
        elif not any(e.get("judged", True) for e in st.get("scan", [])):
            stability = "stability: not judged (no window can pin the model)"
        else:
            stability = "stability: stable"
        num = lambda v, f: "n/a" if v is None else format(v, f)
        print(f"  fit #{rec.get('id')} {label}: {rec.get('status', '')} protocol={rec.get('protocol')} "
              f"n_points={res.get('n_points')} chi2/dof={num(res.get('chi2_dof'), '.3g')} "
              f"(dof {res.get('dof')}, p={num(res.get('p_value'), '.2g')}) {stability}"
              + ("" if res.get("converged", True) else f"  NOT CONVERGED: {res.get('message', '')[:160]}"))
        for pname, p in res.get("params", {}).items():
            if isinstance(p, dict) and p.get("value") is not None:
                scaled = p.get("stderr_scaled")
                print(f"      {pname:>10} = {p['value']:.6g} +/- {p.get('stderr') or 0:.2g}"
                      + (f" (x sqrt(chi2/dof): +/- {scaled:.2g})" if scaled is not None and not p.get("fixed") else "")
                      + (" (fixed)" if p.get("fixed") else ""))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["submit", "status"])
    ap.add_argument("campaign_file")
    ap.add_argument("--server", default="http://127.0.0.1:8080")
    ap.add_argument("--token-file")
    ap.add_argument("--wait", action="store_true", help="poll until no job of the campaign is queued or running")
    ap.add_argument("--fit", action="store_true", help="run the campaign's fits (after --wait)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("--dry-run", action="store_true", help="print the expanded specs, submit nothing")
    a = ap.parse_args()
    try:
        campaign = json.load(open(a.campaign_file))
    except (OSError, ValueError) as e:
        sys.exit(f"shearjam_campaign: {a.campaign_file}: {e}")
    if "campaign" not in campaign:
        sys.exit(f"shearjam_campaign: {a.campaign_file}: field campaign is required")
    specs = expand(campaign)
    if a.dry_run:
        print(json.dumps(specs, indent=1))
        return
    token = open(a.token_file).read().strip() if a.token_file else None
    api = Api(a.server, token)
    name = campaign["campaign"]
    if a.command == "status":
        print(json.dumps(counts(api, name)))
        return
    reply = api.call("POST", "/api/jobs", {"jobs": specs})
    jobs = reply["jobs"]
    dup = sum(1 for j in jobs if j.get("duplicate"))
    print(f"campaign {name}: {len(jobs)} jobs, {len(jobs) - dup} new, {dup} already known")
    if a.wait:
        c = wait(api, name, a.timeout)
        if c["failed"]:
            print(f"  warning: {c['failed']} failed jobs (see /api/jobs?campaign={name}&status=failed)")
    if a.fit:
        fit(api, name, campaign.get("fits", []))


if __name__ == "__main__":
    try:
        main()
    except ApiError as e:
        sys.exit(f"shearjam_campaign: {e}")
