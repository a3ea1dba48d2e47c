#!/usr/bin/env python3
"""Start-up cost of a worker process: what every job pays before its first step.

Times `shearjam-worker --help` (loading the program and its shared libraries, static
initialisers, argument parsing; no job) and a whole short job (`run JOB --init CONFIG`, a
LAMMPS-prepared state of --job-n disks, --job-steps MD steps: states.prepared_job; --job-n 0 skips
it), for one or more worker builds, interleaved, repeated, on one CPU (taskset) so the builds meet
the same minutes of this noisy VM. Prints a Markdown report with the machine, command and date:
medians, minima and the shared libraries each build loads (ldd).

usage: bench/startup/run.py [--repeats 30] [--cpu 1] [--job-n 1000] [--job-steps 400] WORKER [WORKER ...]
"""
import argparse, datetime, os, shutil, statistics, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "engine_throughput"))
import states  # noqa: E402


def timed(cmd):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"startup: {' '.join(cmd)} exited with {p.returncode}")
    return wall


def libraries(worker):
    out = subprocess.run(["ldd", worker], capture_output=True, text=True).stdout
    return [line.split()[0] for line in out.splitlines() if line.strip() and "vdso" not in line]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("workers", nargs="+")
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--cpu", type=int, default=1)
    ap.add_argument("--job-n", type=int, default=1000)
    ap.add_argument("--job-steps", type=int, default=400)
    args = ap.parse_args()
    work = tempfile.mkdtemp(prefix="sjstartup")
    out = os.path.join(work, "r.h5")
    cases = [("--help", lambda w: states.pinned([w, "--help"], args.cpu))]
    if args.job_n > 0:
        _, init, job, disks, steps = states.prepared_job(args.job_n, work, args.job_steps)
        cases.append((f"run: {disks} disks, {steps} steps",
                      lambda w: states.pinned([w, "run", job, "--out", out, "--init", init,
                                               "--threads", "1"], args.cpu)))
    times = {(w, c): [] for w in args.workers for c, _ in cases}
    for _ in range(args.repeats):
        for c, make in cases:
            for w in args.workers:
                times[(w, c)].append(timed(make(w)))
    lines = ["# Worker start-up", "",
             f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
             f"- machine: {states.machine_line()}",
             f"- command: {' '.join(sys.argv)}",
             f"- each case {args.repeats} times, builds interleaved, pinned to CPU {args.cpu}; "
             "wall time of the whole process", "",
             "| worker | shared libraries | case | median [ms] | min [ms] | vs first |",
             "|---|---|---|---|---|---|"]
    for c, _ in cases:
        first = statistics.median(times[(args.workers[0], c)])
        for w in args.workers:
            ts = times[(w, c)]
            med = statistics.median(ts)
            lines.append(f"| {w} | {len(libraries(w))} | {c} | {med*1e3:.1f} | {min(ts)*1e3:.1f} | "
                         f"{med/first:.2f}x |")
    shutil.rmtree(work, ignore_errors=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
