#!/usr/bin/env python3
"""The paper's analysis of a finished campaign (docs/results.md), from a running shearjam-server.

Fits every model of the registry on the campaign's points through POST /api/fits (the server's own
fit library: window scan, stability flag, chi2/dof, p-value, scaled errors), prints them side by
side with Otsuki & Hayakawa's numbers, and measures what the campaign cost from its jobs'
wall_seconds and MD steps, so the cost of campaigns/paper-full.json can be estimated from
measured throughput. Standard library only.

  /usr/bin/python3 bench/paper/analyze.py --server http://127.0.0.1:8080 --campaign paper-small \\
      [--full campaigns/paper-full.json] > bench/paper/results.md
"""
import argparse, datetime, json, math, os, platform, sys, urllib.request

PAPER = {  # docs/model.md
    "jammed_fraction": {"phi_J": "0.84250 +/- 0.00004", "alpha": "1.0", "b": "0.0079", "dx": "0.042"},
    "scaling/A": {"y_phi": "1.09 +/- 0.04", "y_phi_p": "1.06 +/- 0.04", "beta": "0.43 +/- 0.01",
                  "y_gamma": "0.47", "y_gamma_p": "0.46"},
    "scaling/B": {"phi_J": "0.84260 +/- 0.0004", "y_phi": "1.0 +/- 0.1", "y_phi_p": "1.0 +/- 0.1",
                  "beta": "0.40 +/- 0.01"},
    "frictional": {"y_phi": "0.97 +/- 0.01", "y_phi_p": "0.98 +/- 0.01", "B": "0.44",
                   "phi_S@0.2": "0.82", "phi_S@0.4": "0.81", "phi_S@0.8": "0.79",
                   "A@0.2": "0.10", "A@0.4": "0.11", "A@0.8": "0.12"},
}
REQUESTS = [("jammed_fraction", {"model": "jammed_fraction"}),
            ("scaling/A", {"model": "scaling", "case": "A"}),
            ("scaling/B", {"model": "scaling", "case": "B"}),
            ("frictional", {"model": "frictional"})]


def call(server, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(server + path, data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=600) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


def fmt(v, e=None):
    if v is None:
        return "-"
    if e is None or not isinstance(e, (int, float)) or not math.isfinite(e):
        return f"{v:.5g}"
    return f"{v:.5g} +/- {e:.2g}"


def all_jobs(server, campaign):
    jobs, offset = [], 0
    while True:
        _, page = call(server, "GET", f"/api/jobs?campaign={campaign}&limit=500&offset={offset}")
        jobs += page["jobs"]
        offset += len(page["jobs"])
        if not page["jobs"] or offset >= page["total"]:
            return jobs


def cost_tables(jobs):
    """Measured cost per job class: SL disk-steps per second, QS MD steps per QS step."""
    sl, qs = {}, {}
    for j in jobs:
        r, s = j.get("result") or {}, j["spec"]
        if j["status"] != "done" or not r.get("wall_seconds"):
            continue
        if s["method"] == "sllod":
            key = "mu > 0" if s["mu"] > 0 else "mu = 0"
            a = sl.setdefault(key, [0.0, 0.0, 0])
            a[0] += r["steps"] * s["N"]
            a[1] += r["wall_seconds"]
            a[2] += 1
        else:
            a = qs.setdefault(s["N"], [0.0, 0.0, 0.0, 0])
            qs_steps = (s["strain_transient"] + s["strain_measure"]) / s["qs"]["dgamma"]
            a[0] += r.get("relax_steps_mean", r["steps"] / qs_steps)
            a[1] += r["wall_seconds"] / qs_steps
            a[2] += r["wall_seconds"]
            a[3] += 1
    return sl, qs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--server", default=os.environ.get("SHEARJAM_SERVER", "http://127.0.0.1:8080"))
    ap.add_argument("--campaign", default="paper-small")
    ap.add_argument("--full", default=None, help="a campaign file whose cost to estimate (paper-full.json)")
    a = ap.parse_args()
    print(f"# Analysis of campaign {a.campaign}\n")
    print(f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}")
    print(f"- machine: {' '.join(platform.uname()[:3])} {platform.machine()}, {os.cpu_count()} cores")
    print(f"- command: {' '.join(sys.argv)}")
    _, health = call(a.server, "GET", "/api/health")
    print(f"- server: {json.dumps({k: health[k] for k in health if k in ('engine_version', 'version')})}")
    jobs = all_jobs(a.server, a.campaign)
    states = {}
    for j in jobs:
        states[j["status"]] = states.get(j["status"], 0) + 1
    print(f"- jobs: {len(jobs)} ({', '.join(f'{v} {k}' for k, v in sorted(states.items()))})\n")

    print("## Fits (the server's fit library, automatic protocol choice: the one with most points)\n")
    for kind, req in REQUESTS:
        code, rec = call(a.server, "POST", "/api/fits", dict(req, campaign=a.campaign))
        print(f"### {kind}\n")
        if code != 200:
            print(f"not fitted: HTTP {code}: {rec}\n")
            continue
        r = rec["result"]
        st = r.get("stability") or {}
        print(f"converged: {r.get('converged')}; points: {r.get('n_points')}; chi2/dof = {fmt(r.get('chi2_dof'))} "
              f"(dof {r.get('dof')}, p = {fmt(r.get('p_value'))}); errors: {r.get('errors')}; "
              f"S-P correlation: {r.get('sp_correlation', '-')}; stability: "
              f"{'UNSTABLE, moved ' + ', '.join(st.get('moved', [])) if st.get('unstable') else 'stable'}; "
              f"window {json.dumps(r.get('window'))}")
        if r.get("message"):
            print(f"\nmessage: {r['message']}")
        print("\n| parameter | this campaign | scaled by sqrt(chi2/dof) | paper |\n|---|---|---|---|")
        for name, p in r["params"].items():
            v, e = p.get("value"), p.get("stderr")
            tag = " (fixed)" if p.get("fixed") else (" (derived)" if p.get("derived") else "")
            print(f"| {name}{tag} | {fmt(v, e)} | {fmt(v, p.get('stderr_scaled'))} | {PAPER.get(kind, {}).get(name, '')} |")
        scan = st.get("scan") or []
        if scan:
            watched = [n for n in ("phi_J", "beta", "y_phi", "y_phi_p", "alpha") if n in r["params"]]
            print("\nwindow scan:\n\n| window | points | converged | judged | " + " | ".join(watched) + " |")
            print("|---|---|---|---|" + "---|" * len(watched))
            for e in scan:
                ps = e.get("params") or {}
                cells = [fmt(ps.get(n, {}).get("value"), ps.get(n, {}).get("stderr")) for n in watched]
                print(f"| {e.get('label')} | {e.get('n_points')} | {e.get('converged')} | {e.get('judged', '-')} | "
                      + " | ".join(cells) + " |")
        print()

    sl, qs = cost_tables(jobs)
    total = sum((j.get("result") or {}).get("wall_seconds", 0) for j in jobs)
    print("## Measured cost\n")
    print(f"Sum of the jobs' wall_seconds: {total:.0f} s = {total / 3600:.2f} core-hours (each job ran on one "
          "thread; two workers on 2 cores).\n")
    print("| SL class | jobs | disk-steps | wall [s] | disk-steps per core-second |\n|---|---|---|---|---|")
    for k, (ds, w, n) in sorted(sl.items()):
        print(f"| {k} | {n} | {ds:.3g} | {w:.0f} | {ds / w:.3g} |")
    print("\n| QS N | jobs | MD steps per QS step (mean over jobs) | core-seconds per QS step | wall [s] |\n|---|---|---|---|---|")
    for N, (steps, wq, w, n) in sorted(qs.items()):
        print(f"| {N} | {n} | {steps / n:.4g} | {wq / n:.3g} | {w:.0f} |")
    if a.full and sl:
        full = json.load(open(a.full))
        rate = {k: ds / w for k, (ds, w, n) in sl.items()}
        print(f"\n## Estimated cost of {os.path.basename(a.full)}\n")
        print("SL from the measured disk-steps per core-second; QS from the measured MD steps per QS step at the\n"
              "largest N here, scaled by N and by dgamma (MD steps per QS step fall slowly with dgamma: taken\n"
              "constant, an upper bound by the factor docs/accuracy.md measures), at the frictionless SL rate.\n")
        sl_h = qs_h = 0.0
        Nq = max(qs) if qs else None
        for sweep in full["sweeps"]:
            spec = dict(full.get("defaults", {}))
            lists = {k: v for k, v in sweep.items() if isinstance(v, list)}
            spec.update({k: v for k, v in sweep.items() if not isinstance(v, list)})
            count = 1
            for v in lists.values():
                count *= len(v)
            Ns = lists.get("N", [spec.get("N")])
            strain = spec["strain_transient"] + spec["strain_measure"]
            if spec.get("method", "sllod") == "sllod":
                mus = lists.get("mu", [spec.get("mu", 0)])
                dt = 0.025 if mus[0] > 0 else 0.05
                r = rate["mu > 0" if mus[0] > 0 else "mu = 0"] if ("mu > 0" if mus[0] > 0 else "mu = 0") in rate else rate["mu = 0"]
                per = count / (len(lists.get("gamma_dot", [1])))
                for g in lists.get("gamma_dot", [spec.get("gamma_dot")]):
                    sl_h += per * strain / (g * dt) * Ns[0] / r / 3600
            elif Nq:
                steps_per_qs = qs[Nq][0] / qs[Nq][3]
                per_n = count / len(Ns)
                for N in Ns:
                    md = strain / spec["qs"]["dgamma"] * steps_per_qs * (N / Nq)
                    qs_h += per_n * md * N / rate["mu = 0"] / 3600
        damped = 123.0  # docs/accuracy.md: damped / FIRE MD steps per QS step, phi = 0.84, N = 256, dgamma 1e-3
        print(f"| part | core-hours |\n|---|---|\n| SL (frictionless and frictional) | {sl_h:.3g} |\n"
              f"| QS, relaxed by FIRE | {qs_h:.3g} |\n"
              f"| QS, relaxed by damped dynamics as the paper (x{damped:g}, docs/accuracy.md near phi_J) | {qs_h * damped:.3g} |\n"
              f"| total with FIRE | {sl_h + qs_h:.3g} |")


if __name__ == "__main__":
    main()
