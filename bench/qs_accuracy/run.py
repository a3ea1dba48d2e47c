#!/usr/bin/python3
"""QS speed/accuracy: what dgamma, f_tol, e_th and the relaxation (damped or FIRE) change and cost.

Real jobs through the local runner (build/worker/shearjam-worker run), frictionless, N = 256 by
default, below (phi = 0.80), near (0.84) and above (0.87) jamming. Parts:
  dgamma  dgamma in {1e-3, 1e-4, 1e-5} with FIRE at every phi (1e-5 on a shorter window and
          fewer seeds), and damped relaxation where it is affordable (--damped)
  tol     at phi = 0.84, one dgamma: f_tol in {1e-7 .. 1e-10} and e_th in {1e-6, 1e-7, 1e-8}
Per setting it prints the seed mean of S (error: the larger of the seed scatter and the pooled
blocking error), the pooled jammed fraction with its 1-sigma binomial (Wilson) interval over the
effective sample count, MD steps per QS step, the largest residual force, MD steps and wall time
per job. The reference of each comparison is the finest setting measured. Writes the Markdown
table to stdout (and --md), PNG plots to --plots; results are cached in --cache, so `--replot`
redraws without running and a rerun only runs missing jobs.

usage: /usr/bin/python3 bench/qs_accuracy/run.py [--quick] [--parts dgamma,tol] [--seeds 3] [--jobs 2]
"""
import argparse, concurrent.futures, os, sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "accuracy"))
from jobs import ROOT, Runner, engine_line, header, write_report  # noqa: E402
from table import fmt, reduce, within, within_jf  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
PHIS = (0.80, 0.84, 0.87)


def plan(a):
    """(part, label, spec) for every job; the windows are chosen to fit the cost (see --help)."""
    jobs = []
    seeds = range(1, a.seeds + 1)
    base = {"N": a.N, "method": "qs", "strain_transient": a.transient, "series_blocks": a.blocks}

    def qs(phi, dgamma, relax, seed, measure, e_th=1e-7, f_tol=1e-9):
        return dict(base, phi=phi, seed=seed, strain_measure=measure,
                    qs={"dgamma": dgamma, "relax": relax, "e_th": e_th, "f_tol": f_tol})

    if "dgamma" in a.parts:
        for phi in PHIS:
            # one short window for every dgamma, the same seeds: paired comparisons
            for dg in a.dgammas:
                for s in range(1, (a.seeds_fine if dg < 1e-4 else a.seeds_short) + 1):
                    jobs.append(("dgamma", (phi, "fire", dg, a.measure_fine), qs(phi, dg, "fire", s, a.measure_fine)))
            # the longer window where it is affordable
            for dg in a.dgammas:
                if dg >= 1e-4:
                    for s in seeds:
                        jobs.append(("dgamma", (phi, "fire", dg, a.measure), qs(phi, dg, "fire", s, a.measure)))
        for phi, dg, n in a.damped:
            for s in range(1, n + 1):
                jobs.append(("dgamma", (phi, "damped", dg, a.measure), qs(phi, dg, "damped", s, a.measure)))
    if "tol" in a.parts:
        for relax in a.tol_relax.split(","):
            for f_tol in a.f_tols:
                for s in seeds:
                    jobs.append(("tol", (relax, "f_tol", f_tol),
                                 qs(a.tol_phi, a.tol_dgamma, relax, s, a.measure, f_tol=f_tol)))
            for e_th in a.e_ths:
                for s in seeds:
                    jobs.append(("tol", (relax, "e_th", e_th),
                                 qs(a.tol_phi, a.tol_dgamma, relax, s, a.measure, e_th=e_th)))
    return jobs


def run_all(runner, jobs, n_parallel):
    """Runs the jobs (at most n_parallel at a time, cheapest-looking first) and groups the results."""
    results = {}
    # cheapest first (coarse dgamma, FIRE), so that a partial run already fills whole rows
    jobs = sorted(jobs, key=lambda j: (j[2]["qs"]["relax"] == "damped", -j[2]["qs"]["dgamma"]))
    with concurrent.futures.ThreadPoolExecutor(max_workers=n_parallel) as pool:
        futures = {pool.submit(runner.run, spec): (part, label) for part, label, spec in jobs}
        seed_of = {id(f): spec["seed"] for f, (_, _, spec) in zip(futures, jobs)}
        for f in concurrent.futures.as_completed(futures):
            r = f.result()
            results.setdefault(futures[f], []).append(None if r is None else dict(r, _seed=seed_of[id(f)]))
    return results


def paired_values(row_results, ref_results):
    """Mean over the seeds both have of S - S_ref, its standard error (nan with one seed) and the
    number of pairs (same seed = same prepared packing and the same strain window: the difference
    is the knob's effect plus the divergence of the trajectories)."""
    mine = {r["_seed"]: r["S"] for r in row_results if r is not None and "failed" not in r}
    ref = {r["_seed"]: r["S"] for r in ref_results if r is not None and "failed" not in r}
    d = [mine[k] - ref[k] for k in sorted(set(mine) & set(ref))]
    if not d:
        return None
    m = sum(d) / len(d)
    e = (sum((x - m) ** 2 for x in d) / (len(d) - 1) / len(d)) ** 0.5 if len(d) > 1 else float("nan")
    return m, e, len(d)


def paired(row_results, ref_results):
    v = paired_values(row_results, ref_results)
    if v is None:
        return "-"
    m, e, n = v
    return f"{m:+.1e} (1 seed)" if n == 1 else f"{m:+.1e} +/- {e:.0e} ({n})"


def dgamma_tables(a, grouped):
    """One table per phi; rows grouped by window. FIRE rows compare with the finest FIRE dgamma of
    the same window, damped rows with FIRE at the same dgamma and window."""
    out = []
    rows = {}
    for phi in PHIS:
        out += [f"### phi = {phi:.2f}", "",
                "| relax | dgamma | strain measured | S (seed mean) | +/- seeds | +/- blocking | compared with "
                "| S agrees (2 sigma) | paired S - S_ref (seeds) | jf agrees "
                "| jammed fraction [1-sigma interval] (n_eff) | MD steps / QS step (max) | largest residual force "
                "| MD steps per job | CPU per job [s] | wall per job [s] |",
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        labels = [k[1] for k in grouped if k[0] == "dgamma" and k[1][0] == phi]
        labels.sort(key=lambda l: (l[3], l[1] != "fire", l[2]))
        for lab in labels:
            rows[lab] = reduce(grouped[("dgamma", lab)])
        for lab in labels:
            if lab[1] == "fire":
                fire = [l for l in labels if l[1] == "fire" and l[3] == lab[3] and rows[l].get("n")]
                ref_lab = min(fire, key=lambda l: l[2]) if fire else None
            else:
                ref_lab = (phi, "fire", lab[2], lab[3])
            ref = rows.get(ref_lab, {})
            if ref_lab == lab:
                cmp = "reference | - | - | -"
            else:
                what = f"fire {ref_lab[2]:g}" if ref.get("n") else "-"
                cmp = (f"{what} | {within(rows[lab], ref)} | "
                       f"{paired(grouped[('dgamma', lab)], grouped.get(('dgamma', ref_lab), []))} | "
                       f"{within_jf(rows[lab], ref)}")
            out.append(line(lab[1], f"{lab[2]:g} | {lab[3]:g}", rows[lab], cmp))
        out.append("")
    return out, rows


def line(first, second, row, ref):
    if not row.get("n"):
        return f"| {first} | {second} | not measured{': ' + row['failed'] if row.get('failed') else ''} |"
    if isinstance(ref, str):
        cmp = ref
    else:
        cmp = (f"{within(row, ref) if ref is not row else 'reference'} | "
               f"{within_jf(row, ref) if ref is not row else 'reference'}")
    return (f"| {first} | {second} | {fmt(row['S'])} | {fmt(row['S_seed'], '.1e')} | {fmt(row['S_block'], '.1e')} | "
            f"{cmp} | "
            f"{row['jf']:.2f} [{row['jf_lo']:.2f}, {row['jf_hi']:.2f}] ({row['jf_neff']:.0f}) | "
            f"{row['relax']:.0f} ({row['relax_max']:.0f}) | {row['residual']:.1e} | {row['steps']:.3g} | {row['cpu']:.1f} | "
            f"{row['wall']:.1f} |")


def tol_tables(a, grouped):
    out = [f"### Stopping criterion at phi = {a.tol_phi}, dgamma = {a.tol_dgamma:g} "
           f"(reference per relaxation: the tightest f_tol at e_th = 1e-7)", "",
           "| relax | knob = value | S (seed mean) | +/- seeds | +/- blocking | S agrees with reference (2 sigma) | jf agrees "
           "| jammed fraction [1-sigma interval] (n_eff) | MD steps / QS step (max) | largest residual force "
           "| MD steps per job | CPU per job [s] | wall per job [s] |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows = {}
    for relax in ("fire", "damped"):
        labels = [k[1] for k in grouped if k[0] == "tol" and k[1][0] == relax]
        labels.sort(key=lambda l: (l[1], l[2]))
        for lab in labels:
            rows[lab] = reduce(grouped[("tol", lab)])
        fl = [l for l in labels if l[1] == "f_tol" and rows[l].get("n")]
        ref = rows[min(fl, key=lambda l: l[2])] if fl else None
        for lab in labels:
            other = "e_th = 1e-7" if lab[1] == "f_tol" else "f_tol = 1e-9"
            out.append(line(relax, f"{lab[1]} = {lab[2]:g} ({other})", rows[lab], ref))
    return out + [""], rows


def plots(a, dg_rows, tol_rows, grouped_cache):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(a.plots, exist_ok=True)
    made = []
    if dg_rows:
        fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
        colours = dict(zip(PHIS, ("tab:blue", "tab:orange", "tab:red")))
        styles = {("fire", a.measure_fine): ("o", "-", 1.0), ("fire", a.measure): ("^", ":", 1.1),
                  ("damped", a.measure): ("s", "--", 1.2)}
        for phi in PHIS:
            for (relax, window), (mk, ls, shift) in styles.items():
                labs = sorted([l for l in dg_rows if l[0] == phi and l[1] == relax and l[3] == window
                               and dg_rows[l].get("n")], key=lambda l: l[2])
                if not labs:
                    continue
                x = [l[2] * shift for l in labs]
                r = [dg_rows[l] for l in labs]
                kw = dict(color=colours[phi], marker=mk, ls=ls)
                ax[0].errorbar(x, [v["S"] for v in r], yerr=[v["err"] for v in r], capsize=3,
                               label=f"phi {phi:.2f} {relax}, window {window:g}", **kw)
                ax[1].errorbar(x, [v["jf"] for v in r], yerr=[[max(0.0, v["jf"] - v["jf_lo"]) for v in r],
                               [max(0.0, v["jf_hi"] - v["jf"]) for v in r]], capsize=3, **kw)
                ax[2].plot(x, [v["relax"] / l[2] for v, l in zip(r, labs)], **kw)
        ax[0].set(xscale="log", ylabel="S (seed mean, +/- err)", xlabel="dgamma")
        ax[0].set_yscale("symlog", linthresh=1e-6)
        ax[1].set(xscale="log", ylabel="jammed fraction (1-sigma Wilson)", xlabel="dgamma", ylim=(-0.05, 1.05))
        ax[2].set(xscale="log", yscale="log", ylabel="MD steps per unit strain", xlabel="dgamma")
        ax[0].legend(fontsize=6)
        fig.suptitle(f"QS at N = {a.N}: S, jammed fraction and cost vs dgamma (markers offset in x for "
                     "readability)", fontsize=10)
        fig.tight_layout()
        p = os.path.join(a.plots, "qs_dgamma.png")
        fig.savefig(p, dpi=75)
        made.append(p)
        # error against cost: the paired deviation from the finest FIRE dgamma of the same window
        fig, axe = plt.subplots(figsize=(6.5, 4.2))
        for phi in PHIS:
            for window, mk in ((a.measure_fine, "o"), (a.measure, "^")):
                fire = [l for l in dg_rows if l[0] == phi and l[1] == "fire" and l[3] == window
                        and dg_rows[l].get("n")]
                if len(fire) < 2:
                    continue
                ref_lab = min(fire, key=lambda l: l[2])
                ref = dg_rows[ref_lab]
                scale = 1.0  # absolute: below jamming both are round-off (~1e-11)
                for l in sorted(fire, key=lambda l: l[2]):
                    if l == ref_lab:
                        continue
                    v = paired_values(grouped_cache[("dgamma", l)], grouped_cache[("dgamma", ref_lab)])
                    if v is None:
                        continue
                    m, e, n = v
                    cost = dg_rows[l]["relax"] / l[2]
                    axe.errorbar([cost], [abs(m) / scale], yerr=[[0], [e / scale if e == e else 0]],
                                 color=colours[phi], marker=mk, ls="none", capsize=3)
                    axe.annotate(f"{l[2]:g} vs {ref_lab[2]:g}", (cost, abs(m) / scale), fontsize=7,
                                 xytext=(3, 3), textcoords="offset points")
                axe.plot([], [], color=colours[phi], marker=mk, ls="none", label=f"phi {phi:.2f}, window {window:g}")
        axe.set(xscale="log", yscale="log", xlabel="cost: MD steps per unit strain",
                ylabel="|S - S_ref|, paired by seed (+ 1 s.e.)")
        axe.legend(fontsize=7)
        axe.set_title("QS (FIRE): deviation of S from the finest dgamma vs cost", fontsize=9)
        fig.tight_layout()
        p = os.path.join(a.plots, "qs_error_vs_cost.png")
        fig.savefig(p, dpi=75)
        made.append(p)
    if tol_rows:
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
        for relax, c in (("fire", "tab:green"), ("damped", "tab:purple")):
            for i, knob in enumerate(("f_tol", "e_th")):
                labs = sorted([l for l in tol_rows if l[0] == relax and l[1] == knob and tol_rows[l].get("n")],
                              key=lambda l: l[2])
                if not labs:
                    continue
                r = [tol_rows[l] for l in labs]
                ax[i].errorbar([v["relax"] for v in r], [v["S"] for v in r], yerr=[v["err"] for v in r],
                               color=c, marker="o", capsize=3, label=relax)
                for v, l in zip(r, labs):
                    ax[i].annotate(f"{knob} {l[2]:g}", (v["relax"], v["S"]), fontsize=7, xytext=(3, 3),
                                   textcoords="offset points")
                ax[i].set(xscale="log", xlabel="MD steps per QS step", ylabel="S (seed mean, +/- err)",
                          title=f"{knob} at phi {a.tol_phi}, dgamma {a.tol_dgamma:g}")
                ax[i].legend(fontsize=7)
        fig.tight_layout()
        p = os.path.join(a.plots, f"qs_tolerances_{'_'.join(a.tol_relax.split(','))}_phi{a.tol_phi:g}.png")
        fig.savefig(p, dpi=80)
        made.append(p)
    return made


def math_hypot(x, y):
    return (x * x + y * y) ** 0.5


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--quick", action="store_true", help="N = 64, 1 seed, dgamma 1e-3 and 1e-4 only, short windows")
    ap.add_argument("--replot", action="store_true", help="only tables and plots from the cache; runs nothing")
    ap.add_argument("--parts", default="dgamma,tol")
    ap.add_argument("--seeds", type=int, default=4, help="seeds of the longer window")
    ap.add_argument("--seeds-short", type=int, default=3, help="seeds of the short window, dgamma >= 1e-4")
    ap.add_argument("--jobs", type=int, default=2, help="jobs run at once (each --threads 1)")
    ap.add_argument("--N", type=int, default=256)
    ap.add_argument("--transient", type=float, default=0.02)
    ap.add_argument("--measure", type=float, default=0.05, help="the longer measured strain (dgamma >= 1e-4)")
    ap.add_argument("--measure-fine", type=float, default=0.01,
                    help="the short measured strain, run at every dgamma (the only one for dgamma < 1e-4)")
    ap.add_argument("--blocks", type=int, default=10)
    ap.add_argument("--dgammas", default="1e-3,1e-4,1e-5", help="FIRE")
    ap.add_argument("--seeds-fine", type=int, default=2, help="seeds for dgamma < 1e-4")
    ap.add_argument("--damped", default="0.80:1e-3:4,0.80:1e-4:2,0.84:1e-3:1,0.87:1e-3:2",
                    help="damped relaxation runs, phi:dgamma:seeds,... (damped is 10-30x FIRE's cost near phi_J)")
    ap.add_argument("--tol-phi", type=float, default=0.84)
    ap.add_argument("--tol-dgamma", type=float, default=1e-3)
    ap.add_argument("--f-tols", default="1e-7,1e-8,1e-9,1e-10")
    ap.add_argument("--e-ths", default="1e-6,1e-8")
    ap.add_argument("--tol-relax", default="fire", help="relaxations of the tol part (damped: costly near phi_J)")
    ap.add_argument("--cache", default=os.path.join(HERE, "results.jsonl"))
    ap.add_argument("--md", default=os.path.join(HERE, "results.md"))
    ap.add_argument("--plots", default=os.path.join(ROOT, "docs", "accuracy"))
    a = ap.parse_args()
    floats = lambda s: [float(x) for x in s.split(",") if x]
    a.parts = a.parts.split(",")
    a.dgammas = floats(a.dgammas)
    a.damped = [(float(p), float(d), int(n)) for p, d, n in (e.split(":") for e in a.damped.split(",") if e)]
    a.f_tols, a.e_ths = floats(a.f_tols), floats(a.e_ths)
    if a.quick:
        a.N, a.seeds, a.seeds_short, a.dgammas, a.damped = 64, 1, 1, [1e-3, 1e-4], [(0.87, 1e-3, 1)]
        a.transient, a.measure, a.f_tols, a.e_ths = 0.01, 0.02, [1e-8, 1e-9], []
        a.cache, a.md = "/tmp/sj_qs_quick.jsonl", "/tmp/sj_qs_quick.md"
        a.plots = "/tmp/sj_qs_quick_plots"
    runner = Runner(a.build, a.cache, replot=a.replot)
    grouped = run_all(runner, plan(a), a.jobs)
    lines = header(f"QS speed/accuracy at N = {a.N} (frictionless, {a.seeds} seeds per setting)")
    lines += [engine_line(runner),
              f"- windows: strain_transient {a.transient}, then strain_measure {a.measure_fine} at every dgamma "
              f"(same seeds: paired) or {a.measure} (dgamma >= 1e-4); series_blocks {a.blocks}; "
              "e_th = 1e-7, f_tol = 1e-9 unless named",
              "- S error: the larger of the seed scatter (standard error over seeds) and the pooled blocking error;"
              " 'agrees' = |S - S_ref| <= 2 combined errors", ""]
    dg_rows, tol_rows = {}, {}
    if "dgamma" in a.parts:
        lines += ["## dgamma", ""]
        t, dg_rows = dgamma_tables(a, grouped)
        lines += t
    if "tol" in a.parts:
        lines += ["## f_tol and e_th", ""]
        t, tol_rows = tol_tables(a, grouped)
        lines += t
    made = plots(a, dg_rows, tol_rows, grouped)
    write_report(lines, a.md, made, ROOT)


if __name__ == "__main__":
    main()
