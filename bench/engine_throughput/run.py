#!/usr/bin/env python3
"""Engine throughput, shearjam vs LAMMPS, side by side from the same prepared state.

For each N: bench/lammps/gen_init.py + prep.lmp make one prepared state (phi = 0.84); then,
interleaved and repeated, shearjam's step loop (build/bench/engine_throughput/sj_bench_engine)
and LAMMPS' shear.lmp (gran/hooke, gamma_dot = 1e-4, dt = 0.05, a few neighbour skins, best taken)
run the same number of steps on 1 and 2 cores. Prints a markdown report with the machine, the
command and the date; medians of the repeats, and the ratio.

usage: bench/engine_throughput/run.py [--sizes 1000,4000,16000,64000] [--repeats 3] [--build build]
"""
import argparse, datetime, json, os, platform, re, shutil, statistics, subprocess, sys, tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def lammps_dir():
    cand = os.path.join(ROOT, "bench", "lammps")
    if not os.path.exists(os.path.join(cand, "shear.lmp")):
        sys.exit("run.py: cannot find bench/lammps (gen_init.py, prep.lmp, shear.lmp)")
    return cand


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def run(cmd, cwd=None):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"run.py: {' '.join(cmd)} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p.stdout


def lammps_rate(work, data, n, steps, skin, ranks, gdot):
    cmd = ["lmp", "-nocite", "-log", "none", "-in", os.path.join(lammps_dir(), "shear.lmp"),
           "-var", "data", data, "-var", "gdot", str(gdot), "-var", "fric", "0",
           "-var", "skin", str(skin), "-var", "nrun", str(steps), "-var", "thevery", str(steps)]
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    out = run(cmd, cwd=work)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", out)
    sec = float(loops[-1][0])
    first = re.search(r"Step v_strain v_S v_P c_tmp\s*\n\s*0\s+\S+\s+(\S+)\s+(\S+)", out)
    return n * steps / sec, (float(first.group(1)), float(first.group(2))) if first else None


def ours_rate(exe, data, steps, threads, gdot):
    out = json.loads(run([exe, data, str(gdot), str(steps), str(threads)]))
    return out["particle_steps_per_s"], (out["S0"], out["P0"]), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,4000,16000,64000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--skins", default="0.1,0.2,0.3", help="LAMMPS neighbour skins tried")
    ap.add_argument("--gamma-dot", type=float, default=1e-4)
    args = ap.parse_args()
    exe = os.path.join(args.build, "bench", "engine_throughput", "sj_bench_engine")
    if not os.path.exists(exe):
        sys.exit(f"run.py: build {exe} first (cmake --build build --target sj_bench_engine)")
    if not shutil.which("lmp"):
        sys.exit("run.py: LAMMPS not found: apt-get install lammps")
    ld = lammps_dir()
    lines = ["# Engine throughput: shearjam vs LAMMPS (frictionless, phi = 0.84, gamma_dot = %g, dt = 0.05)" % args.gamma_dot,
             "", f"- date: {datetime.datetime.now().isoformat(timespec='seconds')}",
             f"- machine: {platform.node()} {platform.machine()}, {cpu_model()}, {os.cpu_count()} cores, "
             f"{platform.system()} {platform.release()}",
             f"- command: {' '.join(sys.argv)}",
             f"- LAMMPS: {run(['lmp', '-h']).splitlines()[1].strip()}; shearjam: {exe}",
             f"- medians of {args.repeats} interleaved repeats; LAMMPS at its best skin of {args.skins}; "
             "'2 cores' = 2 OpenMP threads (shearjam) vs 2 MPI ranks (LAMMPS, no OMP package in Debian's build)",
             "", "| N | cores | steps | shearjam [M particle-steps/s] | LAMMPS [M particle-steps/s] | LAMMPS skin | ratio |",
             "|---|---|---|---|---|---|---|"]
    checks = []
    for n in [int(x) for x in args.sizes.split(",")]:
        work = tempfile.mkdtemp(prefix=f"sjbench{n}_")
        run([sys.executable, os.path.join(ld, "gen_init.py"), str(n), "0.84", "1", "init.data"], cwd=work)
        run(["lmp", "-nocite", "-log", "none", "-in", os.path.join(ld, "prep.lmp"), "-var", "init", "init.data",
             "-var", "out", "prep.data"], cwd=work)
        data = os.path.join(work, "prep.data")
        steps = max(500, min(20000, int(2e7 / n)))
        skins = [float(s) for s in args.skins.split(",")]
        for cores in (1, 2):
            ours, theirs = [], {s: [] for s in skins}
            for _ in range(args.repeats):
                r, s0, _ = ours_rate(exe, data, steps, cores, args.gamma_dot)
                ours.append(r)
                for sk in skins:
                    lr, ls0 = lammps_rate(work, data, n, steps, sk, cores, args.gamma_dot)
                    theirs[sk].append(lr)
            best = max(skins, key=lambda s: statistics.median(theirs[s]))
            mo, ml = statistics.median(ours), statistics.median(theirs[best])
            lines.append(f"| {n} | {cores} | {steps} | {mo/1e6:.2f} | {ml/1e6:.2f} | {best} | {mo/ml:.2f}x |")
            print(lines[-1], flush=True)
            if cores == 1:
                checks.append((n, s0, ls0))
        shutil.rmtree(work, ignore_errors=True)
    lines += ["", "Cross-check of the contact law: virial S and P of the prepared state with the streaming profile",
              "(step 0), shearjam's `evaluate_forces` vs LAMMPS' first thermo line:", "",
              "| N | S shearjam | S LAMMPS | P shearjam | P LAMMPS |", "|---|---|---|---|---|"]
    for n, s0, ls0 in checks:
        lines.append(f"| {n} | {s0[0]:.8g} | {ls0[0]:.8g} | {s0[1]:.8g} | {ls0[1]:.8g} |" if ls0 else f"| {n} | {s0[0]:.8g} | - | {s0[1]:.8g} | - |")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
