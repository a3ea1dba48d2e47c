#!/usr/bin/env python3
"""Cost of one quasi-static step near jamming, damped relaxation vs FIRE, and where the time goes.

For each relaxation: a seeded N = 1024 job at phi = 0.84 (near phi_J = 0.8425) is prepared and
sheared a little (--pre, strain 0.005) to leave the preparation's transient, then continued with --init
for `--strain` more strain at dgamma = 1e-4, timed as a user sees it (the whole `shearjam-worker run`
process), then run again under `perf record -e cpu-clock` for the profile. Prints a Markdown
report: seconds and MD steps per QS step (the result's relax_steps_mean) and the top functions by CPU samples.

usage: bench/qs_cost/run.py [--build build] [--N 1024] [--phi 0.84] [--strain 0.01] [--dgamma 1e-4]
       [--pre 0.005]
"""
import argparse, datetime, json, os, re, shutil, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "engine_throughput"))
import states  # noqa: E402


def job(path, n, phi, relax, strain, dgamma):
    spec = {"phi": phi, "N": n, "method": "qs", "mu": 0.0, "seed": 1, "strain_transient": 0.0,
            "strain_measure": strain, "series_blocks": 4, "qs": {"dgamma": dgamma, "relax": relax}}
    with open(path, "w") as f:
        json.dump(spec, f)


def top_symbols(data, k=8):
    out = subprocess.run(["perf", "report", "-i", data, "--stdio", "--sort", "symbol"], capture_output=True,
                         text=True).stdout
    rows = []
    for line in out.splitlines():
        m = re.match(r"\s*([0-9.]+)%\s+\[[.k]\]\s+(.*)", line)
        if m:
            sym = m.group(2).replace("(anonymous namespace)::", "").strip()
            sym = re.sub(r"\(.*", "", sym).strip()
            rows.append((float(m.group(1)), sym[:90]))
    return rows[:k]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    ap.add_argument("--N", type=int, default=1024)
    ap.add_argument("--phi", type=float, default=0.84)
    ap.add_argument("--strain", type=float, default=0.01)
    ap.add_argument("--dgamma", type=float, default=1e-4)
    ap.add_argument("--pre", type=float, default=0.005, help="strain sheared before the timed part")
    args = ap.parse_args()
    worker = os.path.join(args.build, "worker", "shearjam-worker")
    perf = shutil.which("perf")
    lines = [f"# Quasi-static step cost: N = {args.N}, phi = {args.phi}, dgamma = {args.dgamma:g}, frictionless",
             "", f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
             f"- machine: {states.machine_line()}", f"- command: {' '.join(sys.argv)}",
             f"- timed: `shearjam-worker run JOB --init PRESHEARED.h5` over strain {args.strain:g} "
             f"({round(args.strain / args.dgamma)} QS steps), whole process, 1 thread", "",
             "| relaxation | s per QS step | MD steps per QS step (mean) | ms per 1000 MD steps | S |",
             "|---|---|---|---|---|"]
    profiles = {}
    work = tempfile.mkdtemp(prefix="sjqs_")
    for relax in ("damped", "fire"):
        pre = os.path.join(work, f"pre_{relax}.json")
        job(pre, args.N, args.phi, relax, args.pre, args.dgamma)
        pre_h5 = os.path.join(work, f"pre_{relax}.h5")
        states.run([worker, "run", pre, "--out", pre_h5])
        main_job = os.path.join(work, f"main_{relax}.json")
        job(main_job, args.N, args.phi, relax, args.strain, args.dgamma)
        out = os.path.join(work, f"main_{relax}.h5")
        cmd = [worker, "run", main_job, "--out", out, "--init", pre_h5]
        # Timed without perf (sampling slowed the FIRE job 1.9x), profiled in a second run.
        t0 = time.perf_counter()
        stdout, _ = states.run(cmd)
        wall = time.perf_counter() - t0
        data = os.path.join(work, f"perf_{relax}.data")
        if perf:
            states.run([perf, "record", "-q", "-e", "cpu-clock", "-o", data, "--"] + cmd)
        summary = json.loads([l for l in stdout.splitlines() if l.startswith("{")][-1])
        qs_steps = round(args.strain / args.dgamma)
        md = summary.get("relax_steps_mean", float("nan"))
        lines.append(f"| {relax} | {wall / qs_steps:.4f} | {md:.1f} | {1e6 * wall / (qs_steps * (md + 1)):.1f} | "
                     f"{summary['S']:.4g} |")
        print(lines[-1], flush=True)
        if perf:
            profiles[relax] = top_symbols(data)
    for relax, rows in profiles.items():
        lines += ["", f"Where the time goes ({relax}; perf record -e cpu-clock, share of samples):", "",
                  "| share | function |", "|---|---|"]
        lines += [f"| {s:.1f}% | `{sym}` |" for s, sym in rows]
    shutil.rmtree(work, ignore_errors=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
