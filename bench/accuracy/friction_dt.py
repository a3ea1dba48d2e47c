#!/usr/bin/python3
"""Order of the frictional time integration: S and P_kin of one trajectory at dt, dt/2, dt/4.

Same seed (same prepared packing), same strain: the runs differ only by dt, so
R = (S(dt) - S(dt/4)) / (S(dt/2) - S(dt/4)) is 3 for a first-order and 5 for a second-order error
(while the trajectories stay close: a long strain window lets chaos decorrelate them and R becomes
noise, which is why the window is short). Defaults: mu = 1, phi = 0.95, N = 256,
gamma_dot = 1e-4, strain 0.01 + 0.02, seed 2, dt = 0.025, 0.0125, 0.00625.

usage: /usr/bin/python3 bench/accuracy/friction_dt.py [--quick] [--dts 0.025,0.0125,0.00625]
"""
import argparse, concurrent.futures, os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jobs import ROOT, Runner, engine_line, header, write_report  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--quick", action="store_true", help="N = 64, strain 0.002 + 0.004")
    ap.add_argument("--replot", action="store_true", help="only the table from the cache; runs nothing")
    ap.add_argument("--mu", type=float, default=1.0)
    ap.add_argument("--phi", type=float, default=0.95)
    ap.add_argument("--N", type=int, default=256)
    ap.add_argument("--gamma-dot", type=float, default=1e-4)
    ap.add_argument("--transient", type=float, default=0.01)
    ap.add_argument("--measure", type=float, default=0.02)
    ap.add_argument("--seeds", default="2")
    ap.add_argument("--dts", default="0.025,0.0125,0.00625", help="dt, dt/2, dt/4 (more: every consecutive triple)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--cache", default=os.path.join(HERE, "friction_dt.jsonl"))
    ap.add_argument("--md", default=os.path.join(HERE, "friction_dt.md"))
    a = ap.parse_args()
    dts = [float(x) for x in a.dts.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    if a.quick:
        a.N, a.transient, a.measure = 64, 0.002, 0.004
        a.cache, a.md = "/tmp/sj_fdt_quick.jsonl", "/tmp/sj_fdt_quick.md"
    runner = Runner(a.build, a.cache, replot=a.replot)
    specs = {(s, dt): {"phi": a.phi, "mu": a.mu, "N": a.N, "gamma_dot": a.gamma_dot, "dt": dt, "seed": s,
                       "strain_transient": a.transient, "strain_measure": a.measure, "series_blocks": 10}
             for s in seeds for dt in dts}
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        res = dict(zip(specs, pool.map(runner.run, specs.values())))
    lines = header(f"Frictional dt convergence: mu = {a.mu:g}, phi = {a.phi}, N = {a.N}, gamma_dot = {a.gamma_dot:g}")
    lines += [engine_line(runner), f"- strain {a.transient} + {a.measure}, series_blocks 10", "",
              "| seed | dt | S | S_err (blocking) | P | P_kin | S_kin | MD steps | wall [s] |",
              "|---|---|---|---|---|---|---|---|---|"]
    for (s, dt), r in res.items():
        if r is None or "failed" in r:
            lines.append(f"| {s} | {dt:g} | {'failed: ' + r['failed'] if r else 'not measured'} |")
            continue
        lines.append(f"| {s} | {dt:g} | {r['S']:.6e} | {r['S_err']:.1e} | {r['P']:.6e} | {r['P_kin']:.4e} | "
                     f"{r['S_kin']:.4e} | {r['steps']} | {r['wall_seconds']:.1f} |")
    lines += ["", "| seed | dt triple | R_S = (S(dt)-S(dt/4))/(S(dt/2)-S(dt/4)) | R_P = same for P | "
              "R_Pkin | S(dt)-S(dt/4) |", "|---|---|---|---|---|---|"]
    for s in seeds:
        for i in range(len(dts) - 2):
            r = [res[(s, dt)] for dt in dts[i:i + 3]]
            if any(x is None or "failed" in x for x in r):
                continue
            ratio = lambda q: (r[0][q] - r[2][q]) / (r[1][q] - r[2][q]) if r[1][q] != r[2][q] else float("nan")
            lines.append(f"| {s} | {dts[i]:g}/{dts[i + 1]:g}/{dts[i + 2]:g} | {ratio('S'):.2f} | {ratio('P'):.2f} | "
                         f"{ratio('P_kin'):.2f} | {r[0]['S'] - r[2]['S']:+.2e} |")
    lines += ["", "Second order gives R = 5, first order R = 3 (R is meaningful while S(dt)-S(dt/4) is well "
              "above the trajectory noise)."]
    write_report(lines, a.md)


if __name__ == "__main__":
    main()
