#!/usr/bin/env python3
"""Engine throughput, shearjam vs LAMMPS, side by side from the same prepared state.

For each N: one LAMMPS-prepared state (bench/lammps/gen_init.py + prep.lmp, phi = 0.84), written
as an HDF5 /config; then, interleaved and repeated, `shearjam-worker run JOB --init CONFIG` (timed
as a user sees it: the whole process, with sampling every 10 steps, block checks, production-length
blocks of 4000 steps, or 4 blocks in a job too short for them, and the HDF5 result) and LAMMPS'
shear.lmp (gran/hooke or gran/hooke/history, timed by its own "Loop time", which leaves out its
start-up; best of a few neighbour skins) on 1 and 2 cores. Prints a Markdown report with the machine, command and date
(medians of the repeats, and ratios) and writes the rows as JSON for plot.py.

--tile K also runs shearjam on the largest size tiled K x K times (a periodic state tiles exactly),
--repeats times per thread count, for the million-disk row (LAMMPS is not run there), and prints
its cost per particle-step against N = 4000's. --tile-steps (2000) is its job's length, in 4
blocks of 500 steps; 400 steps make blocks of 100, 40x shorter than a production block (4000
steps), which pay for their canonical starts five times as often (block_length.py measures what a
block costs; docs/performance.md "What a job costs besides its steps").

usage: bench/engine_throughput/run.py [--sizes 1000,4000,16000,64000] [--repeats 3] [--mu 0]
       [--build build] [--tile 0] [--json out.json]
"""
import argparse, datetime, json, os, shutil, statistics, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import states  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,4000,16000,64000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    ap.add_argument("--skins", default="0.1,0.2", help="LAMMPS neighbour skins tried")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--gamma-dot", type=float, default=1e-4)
    ap.add_argument("--mu", type=float, default=0.0)
    ap.add_argument("--particle-steps", type=float, default=8e7, help="work per run (N * steps)")
    ap.add_argument("--tile", type=int, default=0)
    ap.add_argument("--tile-steps", type=int, default=2000)
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--json", default="")
    ap.add_argument("--pin", type=int, default=None,
                    help="run both codes' 1-core runs on this CPU (taskset); 2-core runs are not pinned")
    args = ap.parse_args()
    worker = states.built_worker(args.build, "run.py")
    if not args.no_lammps and not shutil.which("lmp"):
        sys.exit("run.py: LAMMPS not found: apt-get install lammps")
    fric = 1 if args.mu > 0 else 0
    dt = 0.05 if args.mu == 0 else 0.025
    threads = [int(t) for t in args.threads.split(",")]
    skins = [float(s) for s in args.skins.split(",")]
    law = "frictionless (gran/hooke)" if not fric else f"mu = {args.mu} (gran/hooke/history)"
    lines = [f"# Engine throughput: shearjam vs LAMMPS ({law}, phi = 0.84, gamma_dot = {args.gamma_dot:g}, dt = {dt})",
             "", f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
             f"- machine: {states.machine_line()}",
             f"- command: {' '.join(sys.argv)}",
             f"- shearjam: `{worker} run JOB --init CONFIG.h5 --threads T`, whole process wall time "
             "(start-up, sampling every 10 steps, blocks of 4000 steps or 4 in a shorter job, HDF5 result); peak RSS from /usr/bin/time -v",
             f"- LAMMPS: {states.run(['lmp', '-h'])[0].splitlines()[1].strip() if not args.no_lammps else '-'}; "
             f"its Loop time (start-up excluded), best median of skins {args.skins}; "
             "'2 cores' = 2 MPI ranks (no OMP package in Debian's build)",
             f"- medians of {args.repeats} interleaved repeats"
             + (f"; 1-core runs of both codes pinned to CPU {args.pin} (taskset)" if args.pin is not None else ""), "",
             "| N | cores | steps | shearjam [M particle-steps/s] | LAMMPS [M particle-steps/s] | LAMMPS skin | ratio | shearjam 2/1 cores | RSS [B/disk] |",
             "|---|---|---|---|---|---|---|---|---|"]
    rows = []
    for n in [int(x) for x in args.sizes.split(",")]:
        work = tempfile.mkdtemp(prefix=f"sjbench{n}_")
        data, init, job, n_cfg, steps = states.prepared_job(
            n, work, max(400, int(args.particle_steps / n)), args.mu, args.gamma_dot)
        ours = {t: [] for t in threads}
        rss = {t: [] for t in threads}
        theirs = {(t, s): [] for t in threads for s in skins}
        for _ in range(args.repeats):
            for t in threads:
                cpu = args.pin if t == 1 else None
                wall, r, _ = states.worker_run(worker, job, init, os.path.join(work, "r.h5"), t, cpu=cpu)
                ours[t].append(n * steps / wall)
                rss[t].append(r)
                if args.no_lammps:
                    continue
                for sk in skins:
                    lr, _ = states.lammps_rate(work, data, n, steps, sk, t, args.gamma_dot, fric, dt, cpu=cpu)
                    theirs[(t, sk)].append(lr)
        one = statistics.median(ours[threads[0]])
        for t in threads:
            mo = statistics.median(ours[t])
            row = {"N": n, "threads": t, "steps": steps, "shearjam": mo, "rss_per_disk": max(rss[t]) / n,
                   "shearjam_runs": ours[t]}
            if not args.no_lammps:
                best = max(skins, key=lambda s: statistics.median(theirs[(t, s)]))
                ml = statistics.median(theirs[(t, best)])
                row.update({"lammps": ml, "lammps_skin": best, "lammps_runs": theirs[(t, best)]})
                lam = f"{ml/1e6:.2f} | {best} | {mo/ml:.2f}x"
            else:
                lam = "- | - | -"
            rows.append(row)
            lines.append(f"| {n} | {t} | {steps} | {mo/1e6:.2f} | {lam} | {mo/one:.2f}x | {row['rss_per_disk']:.0f} |")
            print(lines[-1], flush=True)
        if args.tile > 1 and n == max(int(x) for x in args.sizes.split(",")):
            big = os.path.join(work, "big.h5")
            nb, phib = states.write_config(data, big, args.tile)
            bjob = os.path.join(work, "big.json")
            bsteps = states.write_job(bjob, nb, phib, args.tile_steps, args.mu, args.gamma_dot)
            big_rates = {t: [] for t in threads}
            big_rss = {t: [] for t in threads}
            for _ in range(args.repeats):
                for t in threads:
                    # Pinned like the sizes' 1-core runs, so the million-disk row compares with them.
                    wall, r, _ = states.worker_run(worker, bjob, big, os.path.join(work, "big_r.h5"), t,
                                                   cpu=args.pin if t == 1 else None)
                    big_rates[t].append(nb * bsteps / wall)
                    big_rss[t].append(r)
            b_one = statistics.median(big_rates[threads[0]])
            for t in threads:
                rate = statistics.median(big_rates[t])
                r = max(big_rss[t])
                rows.append({"N": nb, "threads": t, "steps": bsteps, "shearjam": rate, "rss_per_disk": r / nb,
                             "tiled_from": n, "shearjam_runs": big_rates[t]})
                lines.append(f"| {nb} | {t} | {bsteps} | {rate/1e6:.2f} | - | - | - | {rate/b_one:.2f}x | {r/nb:.0f} |")
                print(lines[-1], flush=True)
        shutil.rmtree(work, ignore_errors=True)
    lines += scaling_lines(rows, threads)
    print("\n".join(lines))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"header": lines[:9], "mu": args.mu, "rows": rows}, f, indent=1)


def scaling_lines(rows, threads, ref_n=4000):
    """The tiled row's cost per particle-step against N = ref_n's, per thread count (the O(N) target)."""
    out = []
    for t in threads:
        ref = [r for r in rows if r["N"] == ref_n and r["threads"] == t]
        big = [r for r in rows if "tiled_from" in r and r["threads"] == t]
        if ref and big:
            b = big[0]
            out.append(f"- {b['N']} disks ({b['steps']} steps) against {ref_n} ({ref[0]['steps']} steps), {t} "
                       f"thread{'s' if t > 1 else ''}: {ref[0]['shearjam'] / b['shearjam']:.2f}x the cost per "
                       f"particle-step (runs {', '.join(f'{x/1e6:.2f}' for x in b['shearjam_runs'])} M/s)")
    return [""] + out if out else []


if __name__ == "__main__":
    main()
