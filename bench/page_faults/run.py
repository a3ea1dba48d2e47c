#!/usr/bin/env python3
"""Page faults in whole worker jobs: what they cost, and what the allocator settings save.

For each size, one LAMMPS-prepared 16000-disk state (states.prepare, phi = 0.84) tiled k x k
(64000 disks: k = 2, 1,024,000: k = 8; a periodic state at strain 0 tiles exactly), as an --init
config and a job of the engine_throughput protocol's length (4e7 particle-steps, at least 400
steps: 4 blocks). Runs `WORKER run JOB --init CONFIG --threads T` for every WORKER given, and the
last one again with SHEARJAM_HUGE_PAGES=0 (its heap room in transparent huge pages turned off,
docs/performance.md "Page faults") and with that and GLIBC_TUNABLES=glibc.malloc.hugetlb=1
(glibc's allocator asking for huge pages on every heap growth), on 1 and 2 threads, interleaved,
--repeats times. Prints a Markdown report with the machine, command and
date: median wall seconds, minor page faults and peak RSS (/usr/bin/time -v) of each case, and
its speed against the first case of the same size and thread count. Before it, the machine's
cost of a fault from build/bench/page_faults/sj_bench_page_faults.

usage: bench/page_faults/run.py [--repeats 3] [--sizes 64000,1024000] [--cpu 0-1] WORKER [WORKER ...]
"""
import argparse, datetime, json, os, re, statistics, subprocess, sys, tempfile, time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "engine_throughput"))
import states  # noqa: E402

NO_ROOM = "SHEARJAM_HUGE_PAGES=0"
TUNABLE = "GLIBC_TUNABLES=glibc.malloc.hugetlb=1"


def job_run(worker, job, init, out, threads, env, cpu):
    cmd = ["/usr/bin/time", "-v", "taskset", "-c", cpu, worker, "run", job, "--out", out, "--init",
           init, "--threads", str(threads)]
    e = {k: v for k, v in os.environ.items()
         if k not in ("GLIBC_TUNABLES", "SHEARJAM_HUGE_PAGES")}  # the cases' own only
    for setting in env.split():
        k, v = setting.split("=", 1)
        e[k] = v
    t0 = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True, env=e)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        sys.exit(f"page_faults: {' '.join(cmd)} failed:\n{p.stderr[-2000:]}")
    faults = int(re.search(r"Minor \(reclaiming a frame\) page faults: (\d+)", p.stderr).group(1))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) * 1024
    return wall, faults, rss


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("workers", nargs="+")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--sizes", default="64000,1024000")
    ap.add_argument("--cpu", default="0-1", help="taskset CPU list of every run")
    ap.add_argument("--build", default=os.path.join(states.ROOT, "build"))
    a = ap.parse_args()
    print("# Page faults in worker jobs\n")
    print(f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}")
    print(f"- machine: {states.machine_line()}")
    print(f"- command: bench/page_faults/run.py {' '.join(sys.argv[1:])}")
    print(f"- each case {a.repeats} times, interleaved, on CPUs {a.cpu}; wall time of the whole "
          "process, minor faults and peak RSS from /usr/bin/time -v; medians\n")
    micro = os.path.join(a.build, "bench", "page_faults", "sj_bench_page_faults")
    if os.path.exists(micro):
        print("Cost of a fault (`sj_bench_page_faults --mib 256`, CPU 1):\n")
        for policy in ("default", "retained"):
            out = subprocess.run(["taskset", "-c", "1", micro, "--policy", policy], check=True,
                                 capture_output=True, text=True).stdout
            for line in out.splitlines():
                if line.startswith("{"):
                    print(f"    {line}")
        print()
    cases = [(w, "") for w in a.workers] + [(a.workers[-1], NO_ROOM),
                                            (a.workers[-1], f"{NO_ROOM} {TUNABLE}")]
    print("| N | steps | threads | worker | environment | wall [s] | vs first | minor faults | "
          "RSS [B/disk] |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as work:
        data = states.prepare(16000, work)
        for n_want in (int(s) for s in a.sizes.split(",")):
            k = max(1, round((n_want / 16000) ** 0.5))
            init = os.path.join(work, f"config{k}.h5")
            n, phi = states.write_config(data, init, tile=k)
            job = os.path.join(work, f"job{k}.json")
            steps = states.write_job(job, n, phi, max(400, round(4e7 / n)))
            out = os.path.join(work, "out.h5")
            for threads in (1, 2):
                got = {c: [] for c in range(len(cases))}
                for _ in range(a.repeats):
                    for c, (w, env) in enumerate(cases):
                        got[c].append(job_run(w, job, init, out, threads, env, a.cpu))
                base = statistics.median(r[0] for r in got[0])
                for c, (w, env) in enumerate(cases):
                    wall = statistics.median(r[0] for r in got[c])
                    faults = statistics.median(r[1] for r in got[c])
                    rss = statistics.median(r[2] for r in got[c])
                    print(f"| {n} | {steps} | {threads} | `{w}` | {env or '-'} | {wall:.3f} | "
                          f"{base / wall:.3f}x | {faults:.0f} | {rss / n:.0f} |", flush=True)


if __name__ == "__main__":
    main()
