#!/usr/bin/env python3
"""What a job costs besides its steps, and how each part scales on 2 threads.

For each N: one LAMMPS-prepared state (states.prepare, phi = 0.84) as an --init config, and two
jobs of the same block count, one of S MD steps (S = --particle-steps / N, as run.py chooses) and
one of 2 S. Interleaved and repeated, `shearjam-worker run JOB --init CONFIG` on 1 thread (pinned
to --pin) and on 2 threads, timed as a user sees it (the whole process). From the medians:
  steps of S  = T(2 S) - T(S)        what S steps cost
  fixed       = 2 T(S) - T(2 S)      the rest: start-up, the --init read (with its checking child,
                                     docs/hdf5.md), the load, block starts, rattler analyses, the
                                     HDF5 result and exit
and the 2-thread speedup of the whole S-step job, of the 2 S-step job and of the steps alone.
Prints a Markdown report with the machine, the command and the date.

usage: bench/engine_throughput/fixed_cost.py [--sizes 16000,64000] [--repeats 5]
       [--particle-steps 4e7] [--pin 0] [--build build]
"""
import argparse, datetime, json, os, statistics, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import states  # noqa: E402


def job_of(path, base, steps_factor):
    """The job `base` with its measured strain times steps_factor (same blocks, longer each)."""
    with open(base) as f:
        spec = json.load(f)
    spec["strain_measure"] *= steps_factor
    with open(path, "w") as f:
        json.dump(spec, f)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="16000,64000")
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--particle-steps", type=float, default=4e7)
    ap.add_argument("--pin", type=int, default=0, help="CPU of the 1-thread runs (taskset)")
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    args = ap.parse_args()
    worker = states.built_worker(args.build, "fixed_cost.py")
    print("# Fixed cost of a job and the 2-thread speedup of its parts (frictionless, phi = 0.84)\n")
    print(f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}")
    print(f"- machine: {states.machine_line()}")
    print(f"- command: {' '.join(sys.argv)}")
    print(f"- `{worker} run JOB --init CONFIG.h5 --threads T`, whole process wall time; 1-thread runs "
          f"pinned to CPU {args.pin}, 2-thread runs not; medians of {args.repeats} interleaved repeats\n")
    # The workers' own settings only: an inherited SHEARJAM_HUGE_PAGES or GLIBC_TUNABLES would
    # change what is measured.
    env = {k: v for k, v in os.environ.items() if k not in ("SHEARJAM_HUGE_PAGES", "GLIBC_TUNABLES")}
    print("| N | S steps | threads | T(S) [s] | T(2S) [s] | steps of S [s] | fixed [s] | fixed / T(S) |")
    print("|---|---|---|---|---|---|---|---|")
    ratios = []
    for n in [int(x) for x in args.sizes.split(",")]:
        tmp = tempfile.TemporaryDirectory(prefix=f"sjfixed{n}_")
        work = tmp.name
        _, init, job, disks, steps = states.prepared_job(
            n, work, max(400, int(args.particle_steps / n)))
        job2 = os.path.join(work, "job2.json")
        job_of(job2, job, 2)
        wall = {(t, j): [] for t in (1, 2) for j in (job, job2)}
        for _ in range(args.repeats):
            for t in (1, 2):
                for j in (job, job2):
                    w, _, _ = states.worker_run(worker, j, init, os.path.join(work, "r.h5"), t,
                                                env=env, cpu=args.pin if t == 1 else None)
                    wall[(t, j)].append(w)
        med = {k: statistics.median(v) for k, v in wall.items()}
        parts = {}
        for t in (1, 2):
            one, two = med[(t, job)], med[(t, job2)]
            parts[t] = (one, two, two - one, 2 * one - two)
            print(f"| {disks} | {steps} | {t} | {one:.4f} | {two:.4f} | {two - one:.4f} | "
                  f"{2 * one - two:.4f} | {(2 * one - two) / one:.0%} |", flush=True)
        ratio = lambda a, b: a / b if b > 0 else float("nan")  # a noisy fixed part can be <= 0
        ratios.append((disks, steps, ratio(parts[1][0], parts[2][0]), ratio(parts[1][1], parts[2][1]),
                       ratio(parts[1][2], parts[2][2]), ratio(parts[1][3], parts[2][3])))
        tmp.cleanup()
    print("\n| N | S steps | 2/1 threads, job of S | job of 2S | steps alone | fixed part |")
    print("|---|---|---|---|---|---|")
    for disks, steps, a, b, c, f in ratios:
        print(f"| {disks} | {steps} | {a:.2f}x | {b:.2f}x | {c:.2f}x | {f:.2f}x |")


if __name__ == "__main__":
    main()
