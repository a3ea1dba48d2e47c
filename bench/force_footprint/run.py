#!/usr/bin/env python3
"""The force pass's time per row against the rows it covers (sj_bench_force_footprint), on a state
prepared the way every engine benchmark prepares it (bench/engine_throughput/states.py: LAMMPS,
phi = 0.84), with the synthetic comparison. Prints the program's Markdown (machine, date, command).

usage: bench/force_footprint/run.py [--N 16000] [--build build] [--cpu 1]
"""
import argparse, os, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "engine_throughput"))
import states  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--N", type=int, default=16000)
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    ap.add_argument("--cpu", type=int, default=-1, help="pin to this CPU with taskset (-1: no pin)")
    args = ap.parse_args()
    exe = os.path.join(args.build, "bench", "force_footprint", "sj_bench_force_footprint")
    if not os.path.exists(exe):
        sys.exit(f"run.py: build {exe} first")
    rows = ",".join(str(r) for r in range(args.N // 8, args.N + 1, args.N // 8))
    with tempfile.TemporaryDirectory() as work:
        data = states.prepare(args.N, work)
        cmd = [exe, data, "--synthetic", "--rows", rows]
        if args.cpu >= 0:
            cmd = ["taskset", "-c", str(args.cpu)] + cmd
        print(f"bench/force_footprint/run.py --N {args.N}: state prepared by states.prepare "
              f"({args.N} disks, phi = 0.84)\n")
        sys.stdout.flush()
        subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
