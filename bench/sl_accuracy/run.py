#!/usr/bin/python3
"""SL accuracy knobs: what dt, the measured strain window, N and target_rel_error cost and change.

Real jobs through the local runner (build/worker/shearjam-worker run) at gamma_dot = 1e-3 below
(phi = 0.80), near (0.84) and above (0.87) jamming, N = 256 unless N is the knob. Per knob value:
the seed mean of S and P with their standard error over seeds, the mean blocking error bar of one
job, the deviation from the reference (the finest value of the sweep) and the cost per job.
  dt       frictionless 0.0125 .. 0.1 and mu = 0.4 at 0.00625 .. 0.025 (reference: the smallest)
  window   strain_measure 0.25 .. 2 after a transient of 0.5 (reference: the longest)
  N        64, 256, 1024 (reference: 1024)
  target   target_rel_error 0.2, 0.1, 0.05: the strain each seed needed and the realised relative
           error |S - S_ref| / S_ref against a long reference run (RMS over seeds)
Results are cached in --cache (a rerun only runs missing jobs; --replot runs nothing).

usage: /usr/bin/python3 bench/sl_accuracy/run.py [--quick] [--parts dt,window,N,target] [--seeds 4]
"""
import argparse, concurrent.futures, math, os, statistics, sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "accuracy"))
from jobs import ROOT, Runner, engine_line, header, write_report, ok  # noqa: E402
from table import fmt, reduce  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def plan(a):
    base = {"gamma_dot": 1e-3, "N": a.N, "strain_transient": a.transient, "strain_measure": a.measure,
            "series_blocks": 50}
    jobs = []
    seeds = range(1, a.seeds + 1)
    for phi in a.phis:
        b = dict(base, phi=phi)
        if "dt" in a.parts:
            for mu, dts in ((0.0, a.dts), (0.4, a.dts_friction)):
                for dt in dts:
                    for s in seeds:
                        spec = dict(b, dt=dt, seed=s)
                        if mu:
                            spec["mu"] = mu
                        jobs.append((("dt", phi, mu), dt, spec))
        if "window" in a.parts:
            for w in a.windows:
                for s in seeds:
                    jobs.append((("window", phi), w, dict(b, strain_measure=w, seed=s)))
        if "N" in a.parts:
            for n in a.Ns:
                for s in seeds:
                    jobs.append((("N", phi), n, dict(b, N=n, seed=s)))
        if "target" in a.parts:
            for s in range(1, a.target_seeds + 1):
                jobs.append((("target", phi), "reference", dict(b, strain_measure=a.reference, seed=s)))
                for t in a.targets:
                    jobs.append((("target", phi), t, dict(b, strain_measure=a.target_cap, target_rel_error=t,
                                                          series_blocks=a.target_blocks, seed=100 + s)))
    return jobs


def run_all(runner, jobs, n):
    grouped = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=n) as pool:
        futures = {pool.submit(runner.run, spec): (sweep, v) for sweep, v, spec in jobs}
        for f in concurrent.futures.as_completed(futures):
            sweep, v = futures[f]
            grouped.setdefault(sweep, {}).setdefault(v, []).append(f.result())
    return grouped


def knob_table(title, knob, values, ref_value):
    ref = reduce(values[ref_value]) if ref_value in values else {}
    out = [f"#### {title}", "", f"| {knob} | S (seed mean) | +/- seeds | P (seed mean) | +/- seeds | one job's S_err "
           "| (S - S_ref)/S_ref | +/- | MD steps per job | CPU per job [s] | wall per job [s] |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = {}
    for v in sorted(values):
        r = reduce(values[v])
        rows[v] = r
        if not r.get("n"):
            out.append(f"| {v:g} | not measured |")
            continue
        dev = (r["S"] - ref["S"]) / ref["S"] if ref.get("n") else float("nan")
        dev_err = (math.hypot(r["S_seed"], ref["S_seed"]) / abs(ref["S"]) if v != ref_value else 0.0) \
            if ref.get("n") else float("nan")
        one_err = statistics.mean(x["S_err"] for x in ok(values[v]))
        out.append(f"| {v:g} | {fmt(r['S'], '.4e')} | {fmt(r['S_seed'], '.1e')} | {fmt(r['P'], '.4e')} | "
                   f"{fmt(r['P_seed'], '.1e')} | {one_err:.1e} | {dev:+.3f} | {dev_err:.3f} | {r['steps']:.3g} | "
                   f"{r['cpu']:.2f} | {r['wall']:.2f} |")
        r["dev"], r["dev_err"] = dev, dev_err
    return out + [""], rows


def target_table(phi, values, targets):
    ref = reduce(values.get("reference", []))
    out = [f"#### target_rel_error at phi = {phi:.2f} (reference: {ref.get('n', 0)} seeds x strain "
           f"{ref.get('strain', float('nan')):g}, S_ref = {fmt(ref.get('S'))} +/- {fmt(ref.get('S_seed'), '.1e')})", "",
           "| target | seeds | reached | strain measured (mean, max) | reported rel. error (mean) | realised RMS "
           "|S - S_ref|/S_ref | CPU per job [s] | wall per job [s] |", "|---|---|---|---|---|---|---|---|"]
    rows = {}
    for t in targets:
        r = ok(values.get(t, []))
        if not r or not ref.get("n"):
            out.append(f"| {t:g} | not measured |")
            continue
        strains = [x["strain_measured"] for x in r]
        rep = statistics.mean(x["S_err"] / abs(x["S"]) for x in r)
        rms = math.sqrt(statistics.mean(((x["S"] - ref["S"]) / ref["S"]) ** 2 for x in r))
        reached = sum(bool(x.get("target_reached")) for x in r)
        wall = statistics.mean(x["wall_seconds"] for x in r)
        cpu = statistics.mean(x.get("cpu_seconds", float("nan")) for x in r)
        out.append(f"| {t:g} | {len(r)} | {reached} | {statistics.mean(strains):.3g}, {max(strains):.3g} | {rep:.3f} | "
                   f"{rms:.3f} | {cpu:.2f} | {wall:.2f} |")
        rows[t] = dict(strain=statistics.mean(strains), rms=rms, rep=rep, wall=wall, cpu=cpu, n=len(r))
    return out + [""], rows


def plots(a, all_rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(a.plots, exist_ok=True)
    colours = {0.80: "tab:blue", 0.84: "tab:orange", 0.87: "tab:red"}
    panels = [("dt", "dt (frictionless o, mu = 0.4 s)"), ("window", "strain window"), ("N", "N"),
              ("target", "target_rel_error")]
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.8))
    for i, (sweep, title) in enumerate(panels):
        for key, rows in all_rows.items():
            if key[0] != sweep:
                continue
            phi = key[1]
            mk = "s" if sweep == "dt" and key[2] else "o"
            vals = [v for v in sorted(rows) if rows[v].get("n")]
            if sweep == "target":
                x = [rows[v]["cpu"] for v in vals]
                y = [rows[v]["rms"] for v in vals]
                ax[i].plot(x, y, marker=mk, color=colours.get(phi), label=f"phi {phi:.2f}")
            else:
                vals = [v for v in vals if "dev" in rows[v] and rows[v]["dev_err"] > 0]
                x = [rows[v]["cpu"] for v in vals]
                y = [abs(rows[v]["dev"]) for v in vals]
                ax[i].errorbar(x, y, yerr=[rows[v]["dev_err"] for v in vals], marker=mk, ls="none", capsize=3,
                               color=colours.get(phi), label=f"phi {phi:.2f}" + (" mu 0.4" if mk == "s" else ""))
            for xx, yy, v in zip(x, y, vals):
                ax[i].annotate(f"{v:g}", (xx, yy), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ylabel = "realised RMS |S-S_ref|/S_ref" if sweep == "target" else "|S - S_ref| / S_ref (+/- seeds)"
        ax[i].set(xscale="log", yscale="log", xlabel="CPU seconds per job", ylabel=ylabel, title=title)
        ax[i].legend(fontsize=6)
    fig.suptitle(f"SL at gamma_dot = 1e-3: error vs cost (labels: knob value; reference = finest)", fontsize=10)
    fig.tight_layout()
    p = os.path.join(a.plots, "sl_error_vs_cost.png")
    fig.savefig(p, dpi=75)
    return [p]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--quick", action="store_true", help="N = 64, 2 seeds, phi = 0.84 only, short windows")
    ap.add_argument("--replot", action="store_true", help="only tables and plots from the cache; runs nothing")
    ap.add_argument("--parts", default="dt,window,N,target")
    ap.add_argument("--phis", default="0.80,0.84,0.87")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--N", type=int, default=256)
    ap.add_argument("--transient", type=float, default=0.5)
    ap.add_argument("--measure", type=float, default=1.0)
    ap.add_argument("--dts", default="0.0125,0.025,0.05,0.1")
    ap.add_argument("--dts-friction", default="0.00625,0.0125,0.025")
    ap.add_argument("--windows", default="0.25,0.5,1,2")
    ap.add_argument("--Ns", default="64,256,1024")
    ap.add_argument("--targets", default="0.2,0.1,0.05")
    ap.add_argument("--target-seeds", type=int, default=6)
    ap.add_argument("--target-cap", type=float, default=20.0, help="strain_measure of target jobs (the most)")
    ap.add_argument("--target-blocks", type=int, default=400, help="series_blocks of target jobs")
    ap.add_argument("--reference", type=float, default=8.0, help="strain_measure of each reference seed")
    ap.add_argument("--cache", default=os.path.join(HERE, "results.jsonl"))
    ap.add_argument("--md", default=os.path.join(HERE, "results.md"))
    ap.add_argument("--plots", default=os.path.join(ROOT, "docs", "accuracy"))
    a = ap.parse_args()
    floats = lambda s: [float(x) for x in s.split(",") if x]
    a.parts, a.phis = a.parts.split(","), floats(a.phis)
    a.dts, a.dts_friction, a.windows, a.targets = floats(a.dts), floats(a.dts_friction), floats(a.windows), floats(a.targets)
    a.Ns = [int(x) for x in floats(a.Ns)]
    if a.quick:
        a.N, a.seeds, a.phis, a.Ns, a.target_seeds = 64, 2, [0.84], [64, 256], 2
        a.transient, a.measure, a.windows, a.reference, a.target_cap = 0.1, 0.2, [0.1, 0.2], 0.5, 2.0
        a.dts, a.dts_friction, a.targets = [0.025, 0.05], [0.0125, 0.025], [0.2]
        a.cache, a.md, a.plots = "/tmp/sj_sl_quick.jsonl", "/tmp/sj_sl_quick.md", "/tmp/sj_sl_quick_plots"
    runner = Runner(a.build, a.cache, replot=a.replot)
    grouped = run_all(runner, plan(a), a.jobs)
    lines = header(f"SL accuracy knobs at gamma_dot = 1e-3, N = {a.N}, {a.seeds} seeds")
    lines += [engine_line(runner), f"- windows: strain_transient {a.transient}, strain_measure {a.measure}, "
              "series_blocks 50 unless the knob; dt: the default for the friction (0.05 frictionless, 0.025 mu > 0)", ""]
    all_rows = {}
    for phi in a.phis:
        lines += [f"### phi = {phi:.2f}", ""]
        if "dt" in a.parts:
            for mu, dts in ((0.0, a.dts), (0.4, a.dts_friction)):
                t, all_rows[("dt", phi, mu)] = knob_table(f"dt, mu = {mu:g} (reference: dt = {min(dts):g})", "dt",
                                                          grouped.get(("dt", phi, mu), {}), min(dts))
                lines += t
        if "window" in a.parts:
            t, all_rows[("window", phi)] = knob_table("strain window (reference: the longest)", "strain_measure",
                                                      grouped.get(("window", phi), {}), max(a.windows))
            lines += t
        if "N" in a.parts:
            t, all_rows[("N", phi)] = knob_table("N (reference: the largest)", "N", grouped.get(("N", phi), {}),
                                                 max(a.Ns))
            lines += t
        if "target" in a.parts:
            t, all_rows[("target", phi)] = target_table(phi, grouped.get(("target", phi), {}), a.targets)
            lines += t
    made = plots(a, all_rows)
    write_report(lines, a.md, made, ROOT)


if __name__ == "__main__":
    main()
