#!/usr/bin/env python3
"""Two builds of the worker side by side on quasi-static jobs: which relaxes faster, and do they agree.

For each relaxation (damped, FIRE, or those given with --relax): one seeded job (N = 1024,
phi = 0.84 near phi_J by default, frictionless unless --mu) is prepared and sheared by --pre with
WORKER_A, then both builds continue it with --init for --strain more, interleaved, --repeats times
each, timed as a user sees it (the whole process, pinned to --cpu when given). Prints a Markdown
report with the machine, the command and the date: min and median wall seconds of each build,
their ratio (A / B, so > 1 means B is faster), the MD steps per QS step, and whether the two
results are bitwise equal (every dataset but /provenance).

usage: bench/qs_cost/ab.py WORKER_A WORKER_B [--N 1024] [--phi 0.84] [--mu 0] [--strain 0.0004]
       [--pre 0.0004] [--dgamma 1e-4] [--relax damped,fire] [--repeats 5] [--cpu CPU]
"""
import argparse, datetime, json, os, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "engine_throughput"))
import states  # noqa: E402
from ab import same_bits  # noqa: E402


def write_job(path, args, relax, strain):
    spec = {"phi": args.phi, "N": args.N, "method": "qs", "mu": args.mu, "seed": 1,
            "strain_transient": 0.0, "strain_measure": strain, "series_blocks": 4,
            "qs": {"dgamma": args.dgamma, "relax": relax}}
    with open(path, "w") as f:
        json.dump(spec, f)


def timed(cmd):
    t0 = time.perf_counter()
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    return wall, json.loads([l for l in out.splitlines() if l.startswith("{")][-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("worker_a")
    ap.add_argument("worker_b")
    ap.add_argument("--N", type=int, default=1024)
    ap.add_argument("--phi", type=float, default=0.84)
    ap.add_argument("--mu", type=float, default=0.0)
    ap.add_argument("--strain", type=float, default=0.0004)
    ap.add_argument("--pre", type=float, default=0.0004)
    ap.add_argument("--dgamma", type=float, default=1e-4)
    ap.add_argument("--relax", default="damped,fire")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cpu", default=None)
    args = ap.parse_args()
    pin = ["taskset", "-c", args.cpu] if args.cpu is not None else []
    work = tempfile.mkdtemp(prefix="sjqsab_")
    qs_steps = round(args.strain / args.dgamma)
    print(f"# QS A/B: N = {args.N}, phi = {args.phi}, mu = {args.mu}, dgamma = {args.dgamma:g}\n")
    print(f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}")
    print(f"- machine: {states.machine_line()}")
    print(f"- command: {' '.join(sys.argv)}")
    print(f"- timed: `shearjam-worker run JOB --init PRESHEARED.h5` over strain {args.strain:g} "
          f"({qs_steps} QS steps), whole process, 1 thread"
          + (f", pinned to CPU {args.cpu}" if args.cpu is not None else "")
          + f"; {args.repeats} interleaved runs each\n")
    print("| relaxation | A min / median [s] | B min / median [s] | A / B (min, median) | "
          "MD steps per QS step | bitwise equal |")
    print("|---|---|---|---|---|---|")
    for relax in args.relax.split(","):
        pre_job, pre_h5 = (os.path.join(work, f"pre_{relax}.{e}") for e in ("json", "h5"))
        write_job(pre_job, args, relax, args.pre)
        subprocess.run(pin + [args.worker_a, "run", pre_job, "--out", pre_h5], check=True,
                       capture_output=True)
        job = os.path.join(work, f"main_{relax}.json")
        write_job(job, args, relax, args.strain)
        walls = {"A": [], "B": []}
        out = {s: os.path.join(work, f"{relax}_{s}.h5") for s in "AB"}
        md = None
        for _ in range(args.repeats):
            for side, worker in (("A", args.worker_a), ("B", args.worker_b)):
                wall, summary = timed(pin + [worker, "run", job, "--out", out[side], "--init", pre_h5,
                                             "--threads", "1"])
                walls[side].append(wall)
                md = summary.get("relax_steps_mean", md)
        a, b = walls["A"], walls["B"]
        print(f"| {relax} | {min(a):.3f} / {statistics.median(a):.3f} | {min(b):.3f} / "
              f"{statistics.median(b):.3f} | {min(a) / min(b):.3f}, "
              f"{statistics.median(a) / statistics.median(b):.3f} | {md:.0f} | "
              f"{'yes' if same_bits(out['A'], out['B']) else 'NO'} |", flush=True)


if __name__ == "__main__":
    main()
