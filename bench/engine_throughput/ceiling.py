#!/usr/bin/env python3
"""How much a second core can give on this machine: the ceiling for a 2-thread speedup.

Two threads of one run can do no better than two independent 1-thread runs that share nothing
but the hardware. For each N this runs, interleaved and repeated, from one prepared state:
  solo    one `shearjam-worker run --threads 1` alone, pinned to CPU 0, then to CPU 1 (a VM's two
          CPUs need not be equally fast);
  pair    two such runs at once, pinned to CPUs 0 and 1 (each with its own output);
  2 thr   one `--threads 2` run, unpinned (as run.py's 2-core rows);
and prints, from the medians, the pair's combined throughput over the faster solo's (the ceiling:
2.00 when the two CPUs are equally fast and share nothing that limits this code), the 2-thread
speedup over the faster solo and the share of the ceiling it reaches. The same is done for bench/sqrt_div (square roots and divisions out of
L1, nothing from memory), which shows whether the two CPUs share a core's execution units.

usage: bench/engine_throughput/ceiling.py [--sizes 4000,16000,64000] [--mu 0] [--repeats 5]
       [--particle-steps 4e7] [--build build] [--out results_ceiling.md]
"""
import argparse, datetime, os, re, statistics, subprocess, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import states  # noqa: E402


def worker_cmd(worker, job, init, out, threads, cpu):
    return states.pinned([worker, "run", job, "--out", out, "--init", init,
                          "--threads", str(threads)], cpu)


def timed_together(cmds):
    """Wall seconds of each command, all started at once."""
    t0 = time.perf_counter()
    procs = [subprocess.Popen(c, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for c in cmds]
    walls = []
    for p in procs:
        _, err = p.communicate()
        walls.append(time.perf_counter() - t0)
        if p.returncode != 0:
            sys.exit(f"ceiling.py: {' '.join(p.args)} failed:\n{err}")
    return walls


def sqrt_div_ns(binary, cpus):
    """AVX-512 (or the widest listed) ns per pair of bench/sqrt_div on each of cpus, at once."""
    cmds = [states.pinned([binary, "--rounds", "20000"], c) for c in cpus]
    procs = [subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for c in cmds]
    out = []
    for p in procs:
        stdout, err = p.communicate()
        if p.returncode != 0:
            sys.exit(f"ceiling.py: {' '.join(p.args)} failed:\n{err}")
        rows = re.findall(r"^\| (\w+) \| ([0-9.]+) \|$", stdout, re.M)
        out.append(float(rows[-1][1]))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="4000,16000,64000")
    ap.add_argument("--mu", type=float, default=0.0)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--particle-steps", type=float, default=4e7)
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    ap.add_argument("--out", default="")
    args = ap.parse_args()
    worker = os.path.join(args.build, "worker", "shearjam-worker")
    sqrt_div = os.path.join(args.build, "bench", "sqrt_div", "sj_bench_sqrt_div")
    for path in (worker, sqrt_div):
        if not os.path.exists(path):
            sys.exit(f"ceiling.py: build {path} first")
    if os.cpu_count() < 2:
        sys.exit("ceiling.py: needs 2 CPUs")
    lines = ["# Two-core ceiling: two independent 1-thread runs against one, and 2 threads", "",
             f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
             f"- machine: {states.machine_line()}",
             f"- command: {' '.join(sys.argv)}",
             f"- shearjam: `{worker} run JOB --init CONFIG.h5`, whole-process wall time; phi = 0.84, "
             f"mu = {args.mu}, gamma_dot = 1e-4; medians of {args.repeats} interleaved repeats",
             "- solo k: 1 thread alone on CPU k; pair k: the run on CPU k while another runs on the "
             "other CPU; 2 thr: one run with --threads 2, unpinned",
             "- ceiling = (1/pair 0 + 1/pair 1) / (1/faster solo): what two perfectly balanced "
             "threads that share nothing could reach; speedups are over the faster solo", "",
             "| N | steps | solo 0 [s] | solo 1 [s] | pair 0 [s] | pair 1 [s] | ceiling | 2 thr [s] | 2 thr speedup | share of ceiling |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for n_req in [int(s) for s in args.sizes.split(",")]:
        work = tempfile.mkdtemp(prefix=f"sjceil{n_req}_")
        _, init, job, n, steps = states.prepared_job(
            n_req, work, max(400, int(args.particle_steps / n_req)), args.mu)
        out = [os.path.join(work, f"o{k}.h5") for k in range(2)]
        solo, pair, two = ([], []), ([], []), []
        for _ in range(args.repeats):
            for k in range(2):
                solo[k].extend(timed_together([worker_cmd(worker, job, init, out[0], 1, k)]))
            walls = timed_together([worker_cmd(worker, job, init, out[k], 1, k) for k in range(2)])
            for k in range(2):
                pair[k].append(walls[k])
            two += timed_together([worker_cmd(worker, job, init, out[0], 2, None)])
        s = [statistics.median(v) for v in solo]
        p = [statistics.median(v) for v in pair]
        t = statistics.median(two)
        fast = min(s)
        ceiling = fast * (1 / p[0] + 1 / p[1])
        lines.append(f"| {n} | {steps} | {s[0]:.3f} | {s[1]:.3f} | {p[0]:.3f} | {p[1]:.3f} | "
                     f"{ceiling:.2f}x | {t:.3f} | {fast / t:.2f}x | {fast / t / ceiling:.0%} |")
        print(lines[-1], file=sys.stderr)
    lines += ["", "Compute only (bench/sqrt_div, widest vector width, out of L1; lower is faster):", "",
              "| run | ns per pair, CPU 0 | ns per pair, CPU 1 | ceiling |", "|---|---|---|---|"]
    solo0, pairs = [], []
    for _ in range(args.repeats):
        solo0 += sqrt_div_ns(sqrt_div, [0])
        pairs.append(sqrt_div_ns(sqrt_div, [0, 1]))
    s0 = statistics.median(solo0)
    p0 = statistics.median(p[0] for p in pairs)
    p1 = statistics.median(p[1] for p in pairs)
    lines.append(f"| solo | {s0:.3f} | - | - |")
    lines.append(f"| pair | {p0:.3f} | {p1:.3f} | {s0 / p0 + s0 / p1:.2f}x |")
    report = "\n".join(lines) + "\n"
    print(report)
    if args.out:
        with open(args.out, "w") as f:
            f.write(report)


if __name__ == "__main__":
    main()
