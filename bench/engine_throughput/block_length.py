#!/usr/bin/env python3
"""What a job's output blocks cost: one job of S MD steps in B1 blocks and in B2 blocks.

Every output block begins at a canonical state (the state exported in original order, sorted by
cell again, listed again, its forces recomputed: docs/engine.md "Determinism"), so that a resumed
job ends bitwise equal to an uninterrupted one. That costs O(N) once per block, and a job of short
blocks pays it often. This runs the same prepared state (states.prepare, phi = 0.84, tiled
--tile x --tile times: 64000 x 16 = 1,024,000 disks) as a job of --steps steps in --blocks B1 and
in B2 blocks, interleaved (in alternating order), --repeats times, on 1 thread pinned to --pin and
timed as a user sees it (the whole process). The net cost of one block (its start and its rattler
analysis, less the list rebuilds a longer block makes during its steps instead) is the median over
the repeats of (T(B2) - T(B1)) / (B2 - B1), each repeat's two runs adjacent in time (the VM's speed
drifts between minutes, which a difference of the two sides' medians would keep); from it, the
share of such a job that blocks of L steps cost.
Prints a Markdown report with the machine, the command and the date.

usage: bench/engine_throughput/block_length.py [--N 64000] [--tile 4] [--steps 2000]
       [--blocks 4,20] [--repeats 3] [--pin 0] [--build build]
"""
import argparse, datetime, json, os, shutil, statistics, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import states  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=64000)
    ap.add_argument("--tile", type=int, default=4)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--blocks", default="4,20")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--pin", type=int, default=0, help="CPU of the runs (taskset)")
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    args = ap.parse_args()
    worker = states.built_worker(args.build, "block_length.py")
    started = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    b1, b2 = (int(b) for b in args.blocks.split(","))
    if not 1 <= b1 < b2 or args.steps % b1 or args.steps % b2:
        sys.exit("block_length.py: --blocks B1,B2 with 1 <= B1 < B2, both dividing --steps")
    work = tempfile.mkdtemp(prefix="sjblocks_")
    data = states.prepare(args.N, work)
    init = os.path.join(work, "config.h5")
    n, phi = states.write_config(data, init, args.tile)
    jobs = {}
    for b in (b1, b2):
        jobs[b] = os.path.join(work, f"job{b}.json")
        states.write_job(jobs[b], n, phi, args.steps)
        with open(jobs[b]) as f:
            spec = json.load(f)
        spec["strain_measure"] = args.steps * spec["gamma_dot"] * spec["dt"]
        spec["series_blocks"] = b
        with open(jobs[b], "w") as f:
            json.dump(spec, f)
    walls = {b1: [], b2: []}
    for rep in range(args.repeats):
        for b in ((b1, b2) if rep % 2 == 0 else (b2, b1)):  # alternating: no bias from the order
            wall, _, summary = states.worker_run(worker, jobs[b], init, os.path.join(work, "r.h5"), 1,
                                                 cpu=args.pin)
            if summary.get("steps") != args.steps:
                sys.exit(f"block_length.py: the job ran {summary.get('steps')} steps, not {args.steps}")
            walls[b].append(wall)
    shutil.rmtree(work, ignore_errors=True)
    t1, t2 = statistics.median(walls[b1]), statistics.median(walls[b2])
    # Each repeat's two runs are adjacent in time: their difference leaves out the VM's drift from
    # minute to minute, which the medians of each side keep.
    paired = [(w2 - w1) / (b2 - b1) for w1, w2 in zip(walls[b1], walls[b2])]
    per_block = statistics.median(paired)
    steps_cost = (t1 - b1 * per_block) / args.steps  # a step, without any block's cost
    lines = [f"# Output blocks: one {n}-disk job of {args.steps} steps in {b1} and in {b2} blocks",
             "", f"- date: {started}",
             f"- machine: {states.machine_line()}",
             f"- command: {' '.join(sys.argv)}",
             f"- `{worker} run JOB --init CONFIG.h5 --threads 1`, pinned to CPU {args.pin}, whole process "
             f"wall time; medians of {args.repeats} interleaved repeats", "",
             "| blocks | steps a block | wall [s] (runs) |", "|---|---|---|"]
    for b in (b1, b2):
        lines.append(f"| {b} | {args.steps // b} | {statistics.median(walls[b]):.3f} "
                     f"({', '.join(f'{w:.3f}' for w in walls[b])}) |")
    lo, hi = min(paired), max(paired)
    lines += ["", f"One block more: {per_block * 1e3:.0f} ms, {per_block / n * 1e9:.0f} ns a disk, the median of "
              f"the repeats' paired differences (T({b2} blocks) - T({b1})) / {b2 - b1}: "
              f"{', '.join(f'{x * 1e3:.0f}' for x in paired)} ms. That is its canonical start and its rattler "
              "analysis, less the list rebuilds that longer blocks make during their steps instead. The rest "
              f"of the {args.steps}-step job (its steps, start-up, read, load and result) a step: "
              f"{steps_cost * 1e3:.1f} ms."
              + (" The paired differences straddle zero: more repeats, or a larger N." if lo <= 0 <= hi else ""),
              "",
              f"| steps a block | the blocks' share of a {args.steps}-step job |", "|---|---|"]
    for length in (100, 500, 2500, 4000):
        share = per_block / (per_block + length * steps_cost)
        lines.append(f"| {length} | {100 * share:.1f}% |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
