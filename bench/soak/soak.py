#!/usr/bin/python3
"""Soak of the job service on loopback (issue 12 item 7).

8 shearjam-worker processes on short jobs, readers polling the API, kill -9 of a random worker
every few seconds and of the server twice; at the end every submitted job is done exactly once
with its result file matching its row, PRAGMA integrity_check passes, and the server's RSS,
sampled throughout, is flat. Prints machine, command and date first; the last block is what
docs/reliability.md quotes.

usage: /usr/bin/python3 bench/soak/soak.py [--build build] [--minutes 7] [--workers 8]
       [--readers 4] [--steady-seconds 90] [--seed 1] [--keep DIR]

The stored data grows all along (every job adds rows and a file), so after the drain the
readers go on for --steady-seconds with nothing new stored: RSS flat there means no leak per
request; growth during the faults is then what the growing data costs.
"""
import argparse
import collections
import datetime
import json
import os
import platform
import random
import re
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

import h5py


def machine_header(argv):
    cpu = "unknown"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    u = platform.uname()
    print(f"machine: {u.system} {u.node} {u.release} {u.machine}; CPU: {cpu}; {os.cpu_count()} cores")
    print("date: " + datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"))
    print("command: " + " ".join(argv))
    print(flush=True)


def http(port, method, path, body=None, timeout=10):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method,
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            raw = r.read()
            return r.status, json.loads(raw) if raw else None
    except urllib.error.HTTPError as e:
        return e.code, None
    except (urllib.error.URLError, ConnectionError, TimeoutError, OSError):
        return 0, None


def rss_kb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


class Server:
    def __init__(self, build, data, port=0):
        self.build, self.data, self.port, self.starts = build, data, port, 0
        self.proc = None

    def start(self):
        port_file = os.path.join(self.data, "port")
        if os.path.exists(port_file):
            os.remove(port_file)
        log = open(os.path.join(self.data, f"server.log.{self.starts}"), "w")
        self.starts += 1
        self.proc = subprocess.Popen(
            [os.path.join(self.build, "server/shearjam-server"), "--port", str(self.port),
             "--port-file", port_file, "--data", self.data, "--lease-seconds", "3",
             "--fit-debounce", "30"], stdout=log, stderr=subprocess.STDOUT)
        deadline = time.time() + 30
        while time.time() < deadline:
            if os.path.exists(port_file):
                self.port = int(open(port_file).read())
                if http(self.port, "GET", "/api/health")[0] == 200:
                    return
            time.sleep(0.05)
        raise RuntimeError("server did not start")

    def kill9(self):
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()


def spec(seed):
    # 0.1 to 0.5 s of one core each: N = 64 disks, SL shear.
    return {"phi": 0.80 + 0.01 * (seed % 7), "gamma_dot": 1e-2, "N": 64, "seed": seed,
            "strain_transient": 0.1, "strain_measure": 0.4 + 0.1 * (seed % 4),
            "series_blocks": 8, "campaign": "soak"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--minutes", type=float, default=7)
    ap.add_argument("--workers", type=int, default=8)
    ap.add_argument("--readers", type=int, default=4)
    ap.add_argument("--steady-seconds", type=float, default=90)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--keep", default="")
    a = ap.parse_args()
    machine_header([sys.executable] + sys.argv)
    rng = random.Random(a.seed)
    root = a.keep or tempfile.mkdtemp(prefix="sj-soak-")
    data = os.path.join(root, "data")
    os.makedirs(data, exist_ok=True)
    srv = Server(a.build, data)
    srv.start()
    t_start = time.time()
    duration = a.minutes * 60
    stop = threading.Event()
    counts = collections.Counter()

    # Workers: slot i runs w<i>-<generation>; a killed one is replaced at once.
    worker_bin = os.path.join(a.build, "worker/shearjam-worker")
    workers, logs = {}, []

    def start_worker(slot):
        gen = counts[f"gen{slot}"]
        counts[f"gen{slot}"] += 1
        log_path = os.path.join(root, f"w{slot}-{gen}.log")
        logs.append(log_path)
        workers[slot] = subprocess.Popen(
            [worker_bin, "--server", f"http://127.0.0.1:{srv.port}", "--name", f"w{slot}-{gen}",
             "--threads", "1", "--heartbeat", "0.5", "--idle-poll", "0.2",
             "--checkpoint-interval", "0.2"],
            stdout=open(log_path, "w"), stderr=subprocess.STDOUT)

    for slot in range(a.workers):
        start_worker(slot)

    # Submissions keep about 3 jobs per worker queued.
    submitted = []

    def submitter():
        seed = 0
        while not stop.is_set():
            st, j = http(srv.port, "GET", "/api/jobs?status=queued&limit=1")
            queued = j.get("total", 0) if st == 200 and j else None
            if queued is not None and queued < 3 * a.workers:
                batch = [spec(seed + k) for k in range(2 * a.workers)]
                st, _ = http(srv.port, "POST", "/api/jobs", {"jobs": batch})
                if st == 201:
                    submitted.extend(seed + k for k in range(len(batch)))
                    seed += len(batch)
                else:
                    counts["submit_unanswered"] += 1  # retried with the same seeds next round
            time.sleep(0.5)

    def reader():
        paths = ["/api/jobs?limit=50", "/api/jobs?status=done&limit=20", "/api/points?campaign=soak",
                 "/api/health", "/api/fits?campaign=soak", "/api/jobs/1/series"]
        while not stop.is_set():
            st, _ = http(srv.port, "GET", rng.choice(paths))
            counts["reads_ok" if st == 200 else "reads_unanswered" if st == 0 else f"reads_{st}"] += 1
            time.sleep(0.05)

    rss = []  # (t, server start index, kB)

    def sampler():
        while not stop.is_set():
            kb = rss_kb(srv.proc.pid)
            if kb:
                rss.append((time.time() - t_start, srv.starts - 1, kb))
            time.sleep(2)

    threads = [threading.Thread(target=submitter), threading.Thread(target=sampler)]
    threads += [threading.Thread(target=reader) for _ in range(a.readers)]
    for t in threads:
        t.start()

    server_kills_at = [duration / 3, 2 * duration / 3]
    next_worker_kill = 5
    while time.time() - t_start < duration:
        now = time.time() - t_start
        if server_kills_at and now >= server_kills_at[0]:
            server_kills_at.pop(0)
            srv.kill9()
            counts["server_kill9"] += 1
            time.sleep(rng.uniform(0.5, 4))  # an outage of up to about a lease
            srv.start()
        if now >= next_worker_kill:
            slot = rng.randrange(a.workers)
            workers[slot].send_signal(signal.SIGKILL)
            workers[slot].wait()
            counts["worker_kill9"] += 1
            start_worker(slot)
            next_worker_kill = now + rng.uniform(2, 8)
        time.sleep(0.1)
    stop.set()
    for t in threads:
        t.join()

    # Drain: no more chaos, every submitted job must finish.
    drain_start = time.time()
    while time.time() - drain_start < 300:
        st, j = http(srv.port, "GET", "/api/jobs?status=done&limit=1")
        if st == 200 and j["total"] >= len(set(submitted)):
            break
        time.sleep(1)
    for w in workers.values():
        w.send_signal(signal.SIGTERM)
    for w in workers.values():
        w.wait(timeout=60)
    drain_seconds = time.time() - drain_start

    # Steady phase: the same readers, nothing new stored, no faults.
    stop.clear()
    steady = []
    readers = [threading.Thread(target=reader) for _ in range(a.readers)]
    for t in readers:
        t.start()
    steady_start = time.time()
    while time.time() - steady_start < a.steady_seconds:
        steady.append(rss_kb(srv.proc.pid))
        time.sleep(1)
    stop.set()
    for t in readers:
        t.join()
    final_rss = rss_kb(srv.proc.pid)
    srv.proc.send_signal(signal.SIGTERM)
    srv.proc.wait(timeout=60)

    # Checks, on the files.
    db = sqlite3.connect(f"file:{data}/shearjam.sqlite?mode=ro", uri=True)
    integrity = db.execute("PRAGMA integrity_check").fetchone()[0]
    by_status = dict(db.execute("SELECT status, count(*) FROM jobs GROUP BY status").fetchall())
    rows = db.execute("SELECT id, summary, spec FROM jobs WHERE status = 'done'").fetchall()
    seeds_stored = collections.Counter(json.loads(s)["seed"] for _, _, s in
                                       db.execute("SELECT id, summary, spec FROM jobs").fetchall())
    attempts = collections.Counter(n for (n,) in db.execute("SELECT attempts FROM jobs").fetchall())
    mismatched, missing = [], []
    for jid, summary, _ in rows:
        path = f"{data}/results/job-{jid}.h5"
        if not os.path.exists(path):
            missing.append(jid)
            continue
        s = json.loads(summary)
        with h5py.File(path, "r") as f:
            r = f["result"].attrs
            if any(abs(float(r[k]) - s[k]) > 1e-12 * abs(s[k]) for k in ("S", "P", "z")):
                mismatched.append(jid)
    done_lines = collections.Counter()
    for p in logs:
        for line in open(p, errors="replace"):
            m = re.search(r"job (\d+) done", line)
            if m:
                done_lines[int(m.group(1))] += 1
    twice = [j for j, n in done_lines.items() if n > 1]
    # The done-twice check reads the workers' "job N done" lines: if their wording changed, say so
    # rather than pass on nothing.
    logs_readable = sum(done_lines.values()) >= len(rows) // 2
    lost = sorted(set(submitted) - set(seeds_stored))
    dup_specs = [s for s, n in seeds_stored.items() if n > 1]

    print("== soak result ==")
    print(f"duration: {a.minutes:g} min of faults + {drain_seconds:.0f} s drain; "
          f"{a.workers} workers, {a.readers} readers")
    print(f"faults: worker kill -9: {counts['worker_kill9']}, server kill -9: {counts['server_kill9']}, "
          f"submissions unanswered (retried): {counts['submit_unanswered']}")
    print(f"jobs submitted: {len(set(submitted))}; stored: {sum(seeds_stored.values())}; by status: {by_status}")
    print(f"attempts per job: {dict(sorted(attempts.items()))}")
    print(f"lost (submitted, not stored): {len(lost)}; stored twice: {len(dup_specs)}; "
          f"done but not in 'done' after the drain: {len(set(submitted)) - by_status.get('done', 0)}")
    print(f"done jobs: {len(rows)}; result file missing: {len(missing)}; /result differs from row: "
          f"{len(mismatched)}; done twice (two workers logged done): {len(twice)}"
          + ("" if logs_readable else " (WARNING: few 'job N done' lines in the worker logs; check unreliable)"))
    print(f"PRAGMA integrity_check: {integrity}")
    other = {k[6:]: v for k, v in counts.items()
             if k.startswith("reads_") and k not in ("reads_ok", "reads_unanswered")}
    print(f"reads: ok {counts['reads_ok']}, unanswered (server down) {counts['reads_unanswered']}, "
          f"other statuses {other or 'none'}")
    for start in sorted({s for _, s, _ in rss}):
        seg = [kb for t, s, kb in rss if s == start]
        if len(seg) >= 6:
            third = len(seg) // 3
            mid = sorted(seg[third:2 * third])[len(seg[third:2 * third]) // 2]
            last = sorted(seg[2 * third:])[len(seg[2 * third:]) // 2]
            print(f"server RSS, run {start}: {len(seg)} samples, first {seg[0]} kB, median of middle third "
                  f"{mid} kB, of last third {last} kB (ratio {last / mid:.3f}), max {max(seg)} kB")
        else:
            print(f"server RSS, run {start}: {len(seg)} samples {seg}")
    if len(steady) >= 6:
        third = len(steady) // 3
        first_t, last_t = sorted(steady[:third]), sorted(steady[-third:])
        print(f"server RSS, steady phase ({a.steady_seconds:g} s of reads, nothing stored): median of first "
              f"third {first_t[len(first_t) // 2]} kB, of last third {last_t[len(last_t) // 2]} kB "
              f"(ratio {last_t[len(last_t) // 2] / first_t[len(first_t) // 2]:.3f}), max {max(steady)} kB")
    print(f"server RSS at the end: {final_rss} kB")
    ok = (integrity == "ok" and not lost and not dup_specs and not missing and not mismatched
          and not twice and logs_readable and by_status.get("done", 0) == len(set(submitted)))
    print("verdict: " + ("nothing lost, nothing duplicated" if ok else "FAILED (see above)"))
    print(f"data kept in {root}" if a.keep else "")
    if not a.keep:
        shutil.rmtree(root, ignore_errors=True)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
