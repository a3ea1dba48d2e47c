#!/usr/bin/env python3
"""Frictional vs frictionless throughput of shearjam, and the same systems in LAMMPS
(gran/hooke vs gran/hooke/history, mu = 0.4), from one prepared state. Prints a Markdown table
with the machine, the command and the date. Usage: run.py BUILD_DIR [N] [STEPS] [THREADS]"""
import datetime, os, platform, re, subprocess, sys, tempfile, json

def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return "unknown"

def run(cmd, cwd=None):
    return subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, text=True).stdout

def main():
    build = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    steps = int(sys.argv[3]) if len(sys.argv) > 3 else 4000
    threads = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    gdot = 1e-4
    here = os.path.dirname(os.path.abspath(__file__))
    ld = os.path.normpath(os.path.join(here, "..", "lammps"))
    exe = os.path.join(build, "bench", "friction_throughput", "bench_friction_throughput")
    print(f"machine: {' '.join(platform.uname())}; CPU: {cpu_model()}")
    print(f"date: {datetime.datetime.now().isoformat(timespec='seconds')}")
    print(f"command: {' '.join(sys.argv)}")
    print(f"N = {n}, phi = 0.84, gamma_dot = {gdot}, dt = 0.05, {steps} steps, {threads} thread(s)\n")
    with tempfile.TemporaryDirectory() as work:
        run([sys.executable, os.path.join(ld, "gen_init.py"), str(n), "0.84", "1", "init.data"], cwd=work)
        run(["lmp", "-nocite", "-log", "none", "-in", os.path.join(ld, "prep.lmp"), "-var", "init", "init.data",
             "-var", "out", "prep.data"], cwd=work)
        ours = [json.loads(l) for l in run([exe, "prep.data", str(gdot), str(steps), str(threads), "0.4"],
                                           cwd=work).splitlines() if l.startswith("{")]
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
    r0, r1 = ours[0]["particle_steps_per_s"], ours[1]["particle_steps_per_s"]
    print(f"| shearjam | {r0:.3g} | {r1:.3g} | {r0 / r1:.2f} |")
    print(f"| LAMMPS (best skin of 0.1/0.2/0.3, 1 rank) | {lmp[0]:.3g} | {lmp[1]:.3g} | {lmp[0] / lmp[1]:.2f} |")
    print(f"| shearjam / LAMMPS | {r0 / lmp[0]:.2f}x | {r1 / lmp[1]:.2f}x | |")

if __name__ == "__main__":
    main()
