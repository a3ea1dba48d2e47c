#!/usr/bin/env python3
"""Frictional vs frictionless throughput of shearjam, and the same systems in LAMMPS
(gran/hooke vs gran/hooke/history, mu = 0.4), from one prepared state. Prints a Markdown table
with the machine, the command and the date. shearjam's bench runs both laws in one process, one
after the other; it runs REPEATS times (pinned to CPU when given), and the table gives the medians
and the median of the runs' own cost ratios with their range (the VM's speed moves between
minutes, so a single run's ratio is not comparable). Usage:
run.py BUILD_DIR [N] [STEPS] [THREADS] [REPEATS] [CPU]"""
import datetime, os, platform, re, statistics, subprocess, sys, tempfile, json

def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown"

def run(cmd, cwd=None):
    return subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, text=True).stdout

def main():
    build = os.path.abspath(sys.argv[1])  # the runs start in a scratch folder
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    steps = int(sys.argv[3]) if len(sys.argv) > 3 else 4000
    threads = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 1
    cpu = sys.argv[6] if len(sys.argv) > 6 else None
    gdot = 1e-4
    here = os.path.dirname(os.path.abspath(__file__))
    ld = os.path.normpath(os.path.join(here, "..", "lammps"))
    exe = os.path.join(build, "bench", "friction_throughput", "bench_friction_throughput")
    print(f"machine: {' '.join(platform.uname())}; CPU: {cpu_model()}")
    print(f"date: {datetime.datetime.now().isoformat(timespec='seconds')}")
    print(f"command: {' '.join(sys.argv)}")
    print(f"N = {n}, phi = 0.84, gamma_dot = {gdot}, dt = 0.05, {steps} steps, {threads} thread(s), "
          f"{repeats} run(s) of shearjam" + (f" pinned to CPU {cpu}" if cpu is not None else "") + "\n")
    with tempfile.TemporaryDirectory() as work:
        run([sys.executable, os.path.join(ld, "gen_init.py"), str(n), "0.84", "1", "init.data"], cwd=work)
        run(["lmp", "-nocite", "-log", "none", "-in", os.path.join(ld, "prep.lmp"), "-var", "init", "init.data",
             "-var", "out", "prep.data"], cwd=work)
        pin = ["taskset", "-c", cpu] if cpu is not None else []
        runs = []  # (frictionless, frictional) disk-steps/s of each run
        for _ in range(repeats):
            out = run(pin + [exe, "prep.data", str(gdot), str(steps), str(threads), "0.4"], cwd=work)
            rows = [json.loads(l) for l in out.splitlines() if l.startswith("{")]
            runs.append((rows[0]["particle_steps_per_s"], rows[1]["particle_steps_per_s"]))
        lmp = {}
        for fric in (0, 1):
            best = 0
            for skin in (0.1, 0.2, 0.3):
                out = run(["lmp", "-nocite", "-log", "none", "-in", os.path.join(ld, "shear.lmp"), "-var", "data",
                           "prep.data", "-var", "gdot", str(gdot), "-var", "fric", str(fric), "-var", "skin",
                           str(skin), "-var", "nrun", str(steps)], cwd=work)
                loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", out)
                t, _, s = loops[-1]
                best = max(best, n * int(s) / float(t))
            lmp[fric] = best
    print("| code | frictionless (disk-steps/s) | frictional mu=0.4 (disk-steps/s) | cost ratio fric/frictionless |")
    print("|---|---|---|---|")
    r0 = statistics.median(a for a, _ in runs)
    r1 = statistics.median(b for _, b in runs)
    ratios = sorted(a / b for a, b in runs)
    spread = f" (runs {ratios[0]:.2f}-{ratios[-1]:.2f})" if len(runs) > 1 else ""
    print(f"| shearjam | {r0:.3g} | {r1:.3g} | {statistics.median(ratios):.2f}{spread} |")
    print(f"| LAMMPS (best skin of 0.1/0.2/0.3, 1 rank) | {lmp[0]:.3g} | {lmp[1]:.3g} | {lmp[0] / lmp[1]:.2f} |")
    print(f"| shearjam / LAMMPS | {r0 / lmp[0]:.2f}x | {r1 / lmp[1]:.2f}x | |")

if __name__ == "__main__":
    main()
