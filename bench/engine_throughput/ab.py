#!/usr/bin/env python3
"""Two builds of the worker side by side on one prepared state: which is faster, and do they agree.

Prepares one LAMMPS state (states.prepare, phi = 0.84), writes it as an --init config and a job
of --steps MD steps, then runs `WORKER_A run JOB --init CONFIG` and the same with WORKER_B,
interleaved, --repeats times each, timed as a user sees it (the whole process). Prints a Markdown
report with the machine, the command and the date: min and median wall seconds of each build,
their ratio (A / B, so > 1 means B is faster), and whether the two results are bitwise equal
(every dataset of the result files but /provenance). Environment for each side: --env-a, --env-b
(for example SHEARJAM_VECTOR_WIDTH=sse2 to compare vector widths of one build).

--tile K runs the prepared state tiled K x K times (a periodic state tiles exactly: --N 64000
--tile 4 --steps 400 is the million-disk job of run.py's all-sizes protocol); --pin CPU runs
both workers on that CPU (taskset).

usage: bench/engine_throughput/ab.py WORKER_A WORKER_B [--N 4000] [--steps 20000] [--mu 0]
       [--threads 1] [--repeats 7] [--tile K] [--pin CPU] [--env-a K=V] [--env-b K=V]
"""
import argparse, datetime, os, statistics, sys, tempfile, time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import states  # noqa: E402


def datasets(path):
    import h5py  # Debian python (/usr/bin/python3) has h5py and numpy
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: out.__setitem__(name, obj[()])
                     if isinstance(obj, h5py.Dataset) and not name.startswith("provenance") else None)
    return out


def same_bits(a, b):
    import numpy as np
    da, db = datasets(a), datasets(b)
    return da.keys() == db.keys() and all(
        np.array_equal(da[k], db[k], equal_nan=True) if getattr(da[k], "dtype", None) is not None
        and da[k].dtype.kind == "f" else bool(np.array_equal(da[k], db[k])) for k in da)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("worker_a")
    ap.add_argument("worker_b")
    ap.add_argument("--N", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--mu", type=float, default=0.0)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--tile", type=int, default=1)
    ap.add_argument("--pin", type=int, default=None)
    ap.add_argument("--env-a", action="append", default=[])
    ap.add_argument("--env-b", action="append", default=[])
    args = ap.parse_args()
    env = {"A": dict(os.environ), "B": dict(os.environ)}
    for side, pairs in (("A", args.env_a), ("B", args.env_b)):
        for kv in pairs:
            k, v = kv.split("=", 1)
            env[side][k] = v
    work = tempfile.mkdtemp(prefix="sjab_")
    data, init, job, n, steps = states.prepared_job(args.N, work, args.steps, args.mu)
    if args.tile > 1:
        n, phi = states.write_config(data, init, args.tile)
        steps = states.write_job(job, n, phi, args.steps, args.mu)
    walls = {"A": [], "B": []}
    out = {s: os.path.join(work, f"{s}.h5") for s in "AB"}
    for _ in range(args.repeats):
        for side, worker in (("A", args.worker_a), ("B", args.worker_b)):
            wall, _, _ = states.worker_run(worker, job, init, out[side], args.threads, env[side],
                                           args.pin)
            walls[side].append(wall)
    print(f"# A/B: {n} disks, mu = {args.mu}, {steps} steps, {args.threads} thread(s)\n")
    print(f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}")
    print(f"- machine: {states.machine_line()}")
    print(f"- command: {' '.join(sys.argv)}")
    pin = f", pinned to CPU {args.pin}" if args.pin is not None else ""
    print(f"- {args.repeats} interleaved runs each, whole-process wall time{pin}\n")
    print("| build | min [s] | median [s] |\n|---|---|---|")
    for side, worker in (("A", args.worker_a), ("B", args.worker_b)):
        print(f"| {side}: `{worker}` {' '.join(args.env_a if side == 'A' else args.env_b)} | "
              f"{min(walls[side]):.3f} | {statistics.median(walls[side]):.3f} |")
    print(f"\nA / B: {min(walls['A']) / min(walls['B']):.3f} (min), "
          f"{statistics.median(walls['A']) / statistics.median(walls['B']):.3f} (median); "
          f"results bitwise equal: {'yes' if same_bits(out['A'], out['B']) else 'NO'}")


if __name__ == "__main__":
    main()
