"""Prepared states and jobs shared by the throughput benchmarks (bench-only helpers).

prepare(): one LAMMPS-prepared state (bench/lammps/gen_init.py + prep.lmp, phi = 0.84).
write_config(): the same state as an HDF5 /config (docs/hdf5.md) for `shearjam-worker run --init`,
optionally tiled k x k times (a periodic state at strain 0 tiles exactly: the way to a million
disks without preparing one).
write_job(): a job spec whose run is a given number of MD steps in production-sized blocks.
worker_run(): `shearjam-worker run --init` timed as a user sees it (the process, from start to
exit, with its sampling, block checks, HDF5 output), and its peak RSS from /usr/bin/time -v.
"""
import json, math, os, platform, re, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LAMMPS = os.path.join(ROOT, "bench", "lammps")
# Production block length at gamma_dot = 1e-4, dt = 0.05: strain 2 over 100 blocks = 4000 steps.
BLOCK_STRAIN = 0.02


def run(cmd, cwd=None, env=None):
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        sys.exit(f"bench: {' '.join(cmd)} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return p.stdout, p.stderr


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def machine_line():
    return (f"{platform.node()} {platform.machine()}, {cpu_model()}, {os.cpu_count()} cores, "
            f"{platform.system()} {platform.release()}")


def prepare(n, work, phi=0.84, seed=1):
    run([sys.executable, os.path.join(LAMMPS, "gen_init.py"), str(n), str(phi), str(seed), "init.data"], cwd=work)
    run(["lmp", "-nocite", "-log", "none", "-in", os.path.join(LAMMPS, "prep.lmp"), "-var", "init", "init.data",
         "-var", "out", "prep.data"], cwd=work)
    return os.path.join(work, "prep.data")


def read_lammps_data(path):
    """(L, x, y, diameter) of a LAMMPS atom_style sphere data file, disk i = atom id i+1."""
    lines = open(path).read().splitlines()
    n = next(int(l.split()[0]) for l in lines if l.strip().endswith(" atoms"))
    xlo, xhi = next(map(float, l.split()[:2]) for l in lines if "xlo xhi" in l)
    ylo, yhi = next(map(float, l.split()[:2]) for l in lines if "ylo yhi" in l)
    k = next(i for i, l in enumerate(lines) if l.startswith("Atoms"))
    x, y, d = [0.0] * n, [0.0] * n, [0.0] * n
    got, i = 0, k + 1
    while got < n:
        f = lines[i].split()
        i += 1
        if not f:
            continue
        a = int(f[0]) - 1
        d[a], x[a], y[a] = float(f[2]), float(f[4]) - xlo, float(f[5]) - ylo
        got += 1
    return xhi - xlo, x, y, d


def write_config(data, out, tile=1):
    """HDF5 /config of a LAMMPS data file, tiled tile x tile times; returns (N, phi)."""
    import numpy as np  # Debian python (/usr/bin/python3) has numpy and h5py
    import h5py
    L, x, y, d = read_lammps_data(data)
    x, y, d = np.array(x), np.array(y), np.array(d)
    x, y = np.mod(x, L), np.mod(y, L)
    xs, ys, ds = [], [], []
    for a in range(tile):
        for b in range(tile):
            xs.append(x + a * L)
            ys.append(y + b * L)
            ds.append(d)
    x, y, d = np.concatenate(xs), np.concatenate(ys), np.concatenate(ds)
    L *= tile
    n = len(x)
    with h5py.File(out, "w") as f:
        g = f.create_group("config")
        g.attrs["N"] = np.int64(n)
        g.attrs["L"] = np.float64(L)
        g.attrs["strain"] = np.float64(0.0)
        g.attrs["time"] = np.float64(0.0)
        g["position"] = np.stack([x, y], axis=1)
        g["velocity"] = np.zeros((n, 2))
        g["omega"] = np.zeros(n)
        g["diameter"] = d
    return n, float(np.sum(np.pi * d * d / 4.0) / (L * L))


def write_job(path, n, phi, steps, mu=0.0, gamma_dot=1e-4, dt=None):
    """A job of `steps` MD steps (rounded to whole production-length blocks, at least 4)."""
    dt = dt or (0.05 if mu == 0 else 0.025)
    per_step = gamma_dot * dt
    block_steps = max(1, round(BLOCK_STRAIN / per_step))
    blocks = max(4, round(steps / block_steps))
    if blocks * block_steps > steps * 1.5:  # short runs: 4 shorter blocks
        block_steps = max(1, steps // 4)
    spec = {"phi": phi, "N": n, "gamma_dot": gamma_dot, "mu": mu, "dt": dt, "method": "sllod",
            "strain_transient": 0.0, "strain_measure": blocks * block_steps * per_step,
            "series_blocks": blocks}
    with open(path, "w") as f:
        json.dump(spec, f)
    return blocks * block_steps


def prepared_job(n, work, steps, mu=0.0, gamma_dot=1e-4):
    """A LAMMPS-prepared state of about n disks in `work`, as data file, --init config and job of
    about `steps` MD steps. Returns (data, init, job, disks, steps)."""
    data = prepare(n, work)
    init = os.path.join(work, "config.h5")
    disks, phi = write_config(data, init)
    job = os.path.join(work, "job.json")
    return data, init, job, disks, write_job(job, disks, phi, steps, mu, gamma_dot)


def built_worker(build, script):
    """The shearjam-worker of a build folder; exits with a message naming `script` if it is absent."""
    worker = os.path.join(build, "worker", "shearjam-worker")
    if not os.path.exists(worker):
        sys.exit(f"{script}: build {worker} first")
    return worker


def pinned(cmd, cpu):
    """cmd run on one CPU (taskset) when cpu is given."""
    return cmd if cpu is None else ["taskset", "-c", str(cpu)] + cmd


def worker_run(worker, job, init, out, threads, env=None, cpu=None):
    """Wall seconds of the whole process, its peak RSS in bytes and its summary JSON."""
    cmd = ["/usr/bin/time", "-v"] + pinned([worker, "run", job, "--out", out, "--init", init,
                                            "--threads", str(threads)], cpu)
    t0 = time.perf_counter()
    stdout, stderr = run(cmd, env=env)
    wall = time.perf_counter() - t0
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", stderr).group(1)) * 1024
    summary = json.loads(stdout.strip().splitlines()[-1])
    return wall, rss, summary


def lammps_rate(work, data, n, steps, skin, ranks, gdot, fric=0, dt=0.05, cpu=None):
    cmd = pinned(["lmp", "-nocite", "-log", "none", "-in", os.path.join(LAMMPS, "shear.lmp"),
                  "-var", "data", data, "-var", "gdot", str(gdot), "-var", "fric", str(fric),
                  "-var", "skin", str(skin), "-var", "dt", str(dt), "-var", "nrun", str(steps),
                  "-var", "thevery", str(steps)], cpu)
    if ranks > 1:
        cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    out, _ = run(cmd, cwd=work)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", out)
    sec = float(loops[-1][0])
    first = re.search(r"Step v_strain v_S v_P c_tmp\s*\n\s*0\s+\S+\s+(\S+)\s+(\S+)", out)
    return n * steps / sec, (float(first.group(1)), float(first.group(2))) if first else None
