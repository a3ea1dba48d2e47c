#!/usr/bin/env python3
"""SL accuracy knobs: what dt, the measured strain window and N cost and change.

At one state point above jamming (phi = 0.85, gamma_dot = 1e-3, frictionless) it runs real jobs
through the local runner (build/worker/shearjam-worker run) over several seeds and prints, per knob
value, the seed-mean S and P with their standard error over seeds, the mean blocking error bar of
one job, and the wall time per job. Reference values are the finest settings of each sweep.

usage: bench/sl_accuracy/run.py [--build build] [--seeds 4] [--N 256]
"""
import argparse, datetime, json, os, platform, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def cpu_model():
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor()


def run_job(exe, spec, work):
    path = os.path.join(work, "job.json")
    json.dump(spec, open(path, "w"))
    out = subprocess.run([exe, "run", path, "--out", os.path.join(work, "r.h5")], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"sl_accuracy: job {spec} failed: {out.stderr.strip()}")
    return json.loads(out.stdout)


def sweep(exe, base, knob, values, seeds, work):
    rows = []
    for v in values:
        res = []
        for seed in range(1, seeds + 1):
            spec = dict(base, seed=seed)
            spec[knob] = v
            res.append(run_job(exe, spec, work))
        S = [r["S"] for r in res]
        P = [r["P"] for r in res]
        rows.append((v, statistics.mean(S), statistics.stdev(S) / len(S) ** 0.5, statistics.mean(P),
                     statistics.stdev(P) / len(P) ** 0.5, statistics.mean(r["S_err"] for r in res),
                     statistics.median(r["wall_seconds"] for r in res)))
    return rows


def table(title, knob, rows):
    ref = rows[0]
    out = [f"### {title}", "", f"| {knob} | S (seed mean) | +/- | P (seed mean) | +/- | one job's S_err | S - S_ref | wall per job [s] |",
           "|---|---|---|---|---|---|---|---|"]
    for v, s, se, p, pe, serr, w in rows:
        out.append(f"| {v:g} | {s:.4e} | {se:.1e} | {p:.4e} | {pe:.1e} | {serr:.1e} | {s - ref[1]:+.1e} | {w:.2f} |")
    return out + [""]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--N", type=int, default=256)
    a = ap.parse_args()
    exe = os.path.join(a.build, "worker", "shearjam-worker")
    if not os.path.exists(exe):
        sys.exit(f"sl_accuracy: build {exe} first")
    base = {"phi": 0.85, "gamma_dot": 1e-3, "N": a.N, "strain_transient": 0.5, "strain_measure": 1.0,
            "series_blocks": 50}
    work = tempfile.mkdtemp(prefix="sj_slacc_")
    lines = [f"# SL accuracy knobs at phi = 0.85, gamma_dot = 1e-3, N = {a.N}, {a.seeds} seeds", "",
             f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}",
             f"- machine: {platform.node()} {platform.machine()}, {cpu_model()}, {os.cpu_count()} cores",
             f"- command: {' '.join(sys.argv)}", ""]
    lines += table("Time step dt (reference: the first row, the smallest dt)", "dt",
                   sweep(exe, base, "dt", [0.0125, 0.025, 0.05, 0.1], a.seeds, work))
    lines += table("Measured strain window (transient 0.5; reference: the longest)", "strain_measure",
                   list(reversed(sweep(exe, base, "strain_measure", [0.25, 0.5, 1.0, 2.0], a.seeds, work))))
    lines += table("System size N (reference: the largest)", "N",
                   list(reversed(sweep(exe, base, "N", [64, 256, 1024], a.seeds, work))))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
