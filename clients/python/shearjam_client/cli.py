"""shearjam-campaign: submit, follow, inspect and refine campaigns on a shearjam server.

  shearjam-campaign submit CAMPAIGN.json [--wait] [--fit] [--priority P] [--dry-run]
  shearjam-campaign status CAMPAIGN            (a name, or a campaign file)
  shearjam-campaign wait CAMPAIGN
  shearjam-campaign jobs CAMPAIGN [--status S] [--json]   |   jobs --id ID
  shearjam-campaign points CAMPAIGN [--method sllod|qs] [--mu MU] [--format table|json|csv]
  shearjam-campaign fits CAMPAIGN [--run]      (--run: the campaign file's fits)
  shearjam-campaign retry CAMPAIGN | --id ID [ID ...]
  shearjam-campaign cancel CAMPAIGN | --id ID [ID ...]
  shearjam-campaign refine CAMPAIGN --budget CORE_HOURS [--priority P] [--dry-run]

Every command takes --server URL (default $SHEARJAM_SERVER, else http://127.0.0.1:8080) and
--token-file F (default $SHEARJAM_TOKEN_FILE). Exit status: 0 fine, 1 error (unreachable server,
refused request, bad campaign file), 2 the campaign has failed jobs (submit --wait, wait,
status), 3 --timeout passed while waiting.
"""
import argparse
import json
import os
import sys

from . import campaign as campaign_files
from . import refine as refining
from .client import Client
from .errors import ShearjamError, WaitTimeout, format_counts
from .progress import fraction_done

EXIT_ERROR, EXIT_FAILED_JOBS, EXIT_TIMEOUT = 1, 2, 3


def main(argv=None):
    args = _parser().parse_args(argv)
    try:
        return args.handler(args) or 0
    except WaitTimeout as e:
        print(f"shearjam-campaign: {e}", file=sys.stderr)
        return EXIT_TIMEOUT
    except ShearjamError as e:
        print(f"shearjam-campaign: {e}", file=sys.stderr)
        return EXIT_ERROR


def _parser():
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--server", default=None,
                        help="server URL (default $SHEARJAM_SERVER, else http://127.0.0.1:8080)")
    common.add_argument("--token-file", default=None, help="bearer token file (default $SHEARJAM_TOKEN_FILE)")
    common.add_argument("--retries", type=int, default=6, help="retries of a call that cannot connect (6)")
    ap = argparse.ArgumentParser(prog="shearjam-campaign", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def cmd(name, run, help):
        p = sub.add_parser(name, parents=[common], help=help, description=help)
        p.set_defaults(handler=run)
        return p

    def waiting(p):
        p.add_argument("--timeout", type=float, default=None, help="give up waiting after S seconds (exit 3)")
        p.add_argument("--poll", type=float, default=2.0, help="seconds between polls (2)")
        p.add_argument("--quiet", action="store_true", help="no progress lines")

    p = cmd("submit", _submit, "submit a campaign file's jobs (deduplicated by the server)")
    p.add_argument("campaign_file")
    p.add_argument("--wait", action="store_true", help="wait until no job is queued or running")
    p.add_argument("--fit", action="store_true", help="then run the campaign's fits")
    p.add_argument("--priority", type=int, default=None, help="queue priority (default: the file's, else 0)")
    p.add_argument("--dry-run", action="store_true", help="print the expanded specs, submit nothing")
    waiting(p)
    p = cmd("status", _status, "job counts and percentage done of a campaign")
    p.add_argument("campaign")
    p.add_argument("--json", action="store_true")
    p = cmd("wait", _wait, "wait until no job of the campaign is queued or running")
    p.add_argument("campaign")
    waiting(p)
    p = cmd("jobs", _jobs, "list a campaign's jobs, or show one job")
    p.add_argument("campaign", nargs="?")
    p.add_argument("--id", type=int, help="show this job in full")
    p.add_argument("--status", choices=["queued", "running", "done", "failed", "cancelled"])
    p.add_argument("--json", action="store_true", help="the job records as JSON")
    p = cmd("points", _points, "state points averaged over seeds")
    p.add_argument("campaign")
    p.add_argument("--method", choices=["sllod", "qs"])
    p.add_argument("--mu", type=float)
    p.add_argument("--protocol")
    p.add_argument("--format", choices=["table", "json", "csv"], default="table")
    p.add_argument("--per-seed", action="store_true", help="csv: one row per job")
    p = cmd("fits", _fits, "the campaign's latest fits, or run the campaign file's fits")
    p.add_argument("campaign")
    p.add_argument("--run", dest="run_fits", action="store_true", help="run the fits listed in the campaign file")
    p.add_argument("--json", action="store_true")
    for name, run, what in (("retry", _retry, "requeue failed jobs (all of a campaign, or by id)"),
                            ("cancel", _cancel, "cancel queued and running jobs (all of a campaign, or by id)")):
        p = cmd(name, run, what)
        p.add_argument("campaign", nargs="?")
        p.add_argument("--id", type=int, nargs="+", help="job ids instead of a campaign")
    p = cmd("refine", _refine, "add phi points near phi_J and the jammed-fraction crossing within a budget")
    p.add_argument("campaign")
    p.add_argument("--budget", type=float, required=True, help="core-hours to spend")
    p.add_argument("--priority", type=int, default=None, help="queue priority of the new jobs (10)")
    p.add_argument("--min-dphi", type=float, default=None, help="do not split phi intervals below 2x this (1e-4)")
    p.add_argument("--rate-factor", type=float, default=None,
                   help="lower rate = lowest rate / this (default: the ratio of the two lowest)")
    p.add_argument("--phi-j", type=float, default=None, help="use this phi_J instead of the campaign's fit")
    p.add_argument("--dry-run", action="store_true", help="print the plan, submit nothing")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    return ap


def _client(args):
    return Client.from_env(args.server, args.token_file, retries=args.retries,
                           on_retry=lambda n, d, e: print(f"shearjam-campaign: no answer ({e}); retry {n} in {d:.1f} s",
                                                          file=sys.stderr, flush=True))


def _campaign(arg):
    """A campaign argument is a name, or a campaign file (its "campaign" field)."""
    if arg.endswith(".json") or os.path.isfile(arg):
        c = campaign_files.load(arg)
        return c["campaign"], c
    return arg, None


def _submit(args):
    c = campaign_files.load(args.campaign_file)
    if args.dry_run:
        print(json.dumps(campaign_files.expand(c), indent=1))
        return 0
    api = _client(args)
    r = api.submit(c, priority=args.priority)
    print(f"campaign {r['campaign']}: {len(r['jobs'])} jobs, {r['new']} new, {r['duplicates']} already known")
    status = 0
    if args.wait:
        status = _wait_and_report(api, r["campaign"], args)
    if args.fit:
        _run_fits(api, r["campaign"], c.get("fits", []))
    return status


def _wait(args):
    name, _ = _campaign(args.campaign)
    return _wait_and_report(_client(args), name, args)


def _wait_and_report(api, name, args):
    counts = api.wait(name, progress=not args.quiet, timeout=args.timeout, poll=args.poll)
    print(f"campaign {name}: {format_counts(counts)}")
    if counts["failed"]:
        print(f"shearjam-campaign: {counts['failed']} failed jobs (shearjam-campaign jobs {name} --status failed; "
              f"rerun with: shearjam-campaign retry {name})", file=sys.stderr)
        return EXIT_FAILED_JOBS
    return 0


def _status(args):
    name, _ = _campaign(args.campaign)
    api = _client(args)
    counts = api.counts(name)
    running = [j.get("progress") or 0 for j in api.jobs(name, status="running")] if counts["running"] else []
    if args.json:
        print(json.dumps({"campaign": name, "counts": counts, "fraction_done": fraction_done(counts, running)}))
    else:
        print(f"campaign {name}: {100 * fraction_done(counts, running):.1f}% done  {format_counts(counts)}")
    return EXIT_FAILED_JOBS if counts["failed"] else 0


def _jobs(args):
    api = _client(args)
    if args.id is not None:
        print(json.dumps(api.job(args.id), indent=1))
        return 0
    if not args.campaign:
        raise ShearjamError("jobs: give a campaign or --id ID")
    name, _ = _campaign(args.campaign)
    jobs = api.jobs(name, status=args.status)
    if args.json:
        print(json.dumps(jobs, indent=1))
        return 0
    print(f"{'id':>7} {'status':<9} {'method':<6} {'N':>6} {'phi':>8} {'gamma_dot':>9} {'mu':>4} {'seed':>4} "
          f"{'att':>3} {'pri':>3} {'progress':>8}  error")
    for j in jobs:
        s = j.get("spec") or {}
        print(f"{j['id']:>7} {j['status']:<9} {s.get('method', ''):<6} {s.get('N', ''):>6} {s.get('phi', 0):>8.5g} "
              f"{s.get('gamma_dot', 0):>9.3g} {s.get('mu', 0):>4.2g} {s.get('seed', ''):>4} {j.get('attempts', 0):>3} {j.get('priority', 0):>3} "
              f"{100 * (j.get('progress') or 0):>7.1f}%  {(j.get('error') or '')[:100]}")
    print(f"{len(jobs)} jobs")
    return 0


def _points(args):
    api = _client(args)
    name, _ = _campaign(args.campaign)
    if args.format == "csv":
        sys.stdout.write(api.points_csv(name, args.method, args.mu, args.protocol, per_seed=args.per_seed))
        return 0
    pts = api.points(name, args.method, args.mu, args.protocol)
    if args.format == "json":
        print(json.dumps(pts, indent=1))
        return 0
    print(f"{'method':<6} {'N':>6} {'phi':>8} {'gamma_dot':>9} {'mu':>4} {'seeds':>5} {'S':>10} {'S_err':>9} "
          f"{'P':>10} {'jammed':>6}  protocol")
    for p in pts:
        f = p.get("jammed_fraction")
        print(f"{p['method']:<6} {p['N']:>6} {p['phi']:>8.5g} {p['gamma_dot']:>9.3g} {p['mu']:>4.2g} {p['seeds']:>5} "
              f"{p['S']:>10.4g} {p['S_err']:>9.2g} {p['P']:>10.4g} {'' if f is None else format(f, '.3f'):>6}  "
              f"{p['protocol']}")
    print(f"{len(pts)} points")
    return 0


def _fits(args):
    api = _client(args)
    name, c = _campaign(args.campaign)
    if args.run_fits:
        if c is None:
            raise ShearjamError("fits --run needs the campaign file (its \"fits\" list)")
        _run_fits(api, name, c.get("fits", []))
        return 0
    reply = api.fits(name)
    if args.json:
        print(json.dumps(reply, indent=1))
        return 0
    if not reply["fits"]:
        print(f"campaign {name}: no fits yet")
    for rec in reply["fits"]:
        _print_fit(rec, rec.get("kind", ""))
    return 0


def _run_fits(api, name, fits):
    for f in fits:
        body = {k: v for k, v in f.items() if k not in ("model", "case")}
        label = f["model"] + (f"/{f['case']}" if f.get("case") else "")
        try:
            rec = api.fit(name, f["model"], f.get("case"), **body)
        except ShearjamError as e:  # one impossible fit (case A before phi_J exists) is no reason to stop
            print(f"  fit {label}: not made: {e}")
            continue
        _print_fit(rec, label)


def _print_fit(rec, label):
    res = rec.get("result", rec)
    st = res.get("stability") or {}
    if not st:
        stability = "stability: not scanned"
    elif st.get("unstable"):
        stability = f"stability: UNSTABLE (moved: {', '.join(st.get('moved', []))})"
    elif not any(e.get("judged", True) for e in st.get("scan", [])):
        stability = "stability: not judged (no window can pin the model)"
    else:
        stability = "stability: stable"

    def num(v, f):
        return "n/a" if v is None else format(v, f)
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


def _by_id(args, what):
    if args.id:
        return args.id
    if not args.campaign:
        raise ShearjamError(f"{what}: give a campaign or --id ID [ID ...]")
    return _campaign(args.campaign)[0]


def _retry(args):
    replies = _client(args).retry(_by_id(args, "retry"))
    print(f"requeued {len(replies)} jobs" + (f": {', '.join(str(r.get('id')) for r in replies)}" if replies else ""))
    return 0


def _cancel(args):
    replies = _client(args).cancel(_by_id(args, "cancel"))
    print(f"cancelled {len(replies)} jobs" + (f": {', '.join(str(r.get('id')) for r in replies)}" if replies else ""))
    return 0


def _refine(args):
    name, c = _campaign(args.campaign)
    opts = dict((c or {}).get("refine", {}))  # the campaign file may set defaults for the flags
    priority = args.priority if args.priority is not None else opts.get("priority", 10)
    min_dphi = args.min_dphi if args.min_dphi is not None else opts.get("min_dphi", 1e-4)
    rate_factor = args.rate_factor if args.rate_factor is not None else opts.get("rate_factor")
    api = _client(args)
    phi_j, source = (args.phi_j, "--phi-j") if args.phi_j is not None else refining.phi_j_from_fits(api.fits(name))
    p = refining.plan(name, args.budget, api.points(name), api.jobs(name), phi_J=phi_j,
                      phi_J_from=source or "given", min_dphi=min_dphi, rate_factor=rate_factor)
    if args.json:
        print(json.dumps(plan_json(p, priority), indent=1))
    else:
        print(f"refine {name}: phi_J = {'n/a' if p.phi_J is None else format(p.phi_J, '.6g')} ({p.phi_J_from}); "
              f"budget {p.budget:g} core-h; {len(p.candidates)} candidates, {len(p.chosen)} chosen "
              f"({len(p.specs)} jobs, {p.core_hours:.3g} core-h)")
        for cand in p.candidates:
            print("  " + cand.describe())
        for note in p.notes:
            print(f"  note: {note}")
    if args.dry_run or not p.specs:
        return 0
    r = api.submit(p.specs, priority=priority)
    print(f"submitted {len(r['jobs'])} jobs at priority {priority}: {r['new']} new, {r['duplicates']} already known")
    return 0


def plan_json(p, priority):
    return {"campaign": p.campaign, "budget": p.budget, "phi_J": p.phi_J, "phi_J_from": p.phi_J_from,
            "priority": priority, "core_hours": p.core_hours, "notes": p.notes,
            "candidates": [{"reason": c.reason, "method": c.method, "N": c.N, "phi": c.phi, "gamma_dot": c.gamma_dot,
                            "jobs": len(c.specs), "core_hours": c.core_hours, "basis": c.basis, "why": c.why,
                            "chosen": c.chosen} for c in p.candidates],
            "specs": p.specs}


if __name__ == "__main__":
    sys.exit(main())
