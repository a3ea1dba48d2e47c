#!/usr/bin/python3
"""End-to-end cost of durability: one worker's cycle (claim, heartbeat, result upload, complete)
against two shearjam-server binaries side by side, on loopback, on the same disk.

usage: /usr/bin/python3 bench/durability/cycle_cost.py --baseline OLD/shearjam-server
       --candidate NEW/shearjam-server [--cycles 200] [--bytes 262144] [--dir DIR]

The two servers run at once and are driven alternately, cycle by cycle, so both see the same
machine load. Prints machine, command, date, then the median and p99 of each call in ms and
the candidate/baseline ratio of the medians.
"""
import argparse
import datetime
import http.client
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time


def header(argv):
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")),
               "unknown")
    u = platform.uname()
    print(f"machine: {u.system} {u.node} {u.release} {u.machine}; CPU: {cpu}; {os.cpu_count()} cores")
    print("date: " + datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC"))
    print("command: " + " ".join(argv) + "\n", flush=True)


class Srv:
    def __init__(self, binary, data):
        os.makedirs(data, exist_ok=True)
        pf = os.path.join(data, "port")
        self.proc = subprocess.Popen([binary, "--port", "0", "--port-file", pf, "--data", data,
                                      "--fit-debounce", "1000"],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(600):
            if os.path.exists(pf):
                break
            time.sleep(0.05)
        self.port = int(open(pf).read())
        time.sleep(0.2)
        self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)

    def call(self, method, path, body=b"", headers=None, ctype="application/json"):
        h = {"Content-Type": ctype}
        h.update(headers or {})
        t0 = time.perf_counter()
        self.conn.request(method, path, body=body, headers=h)
        r = self.conn.getresponse()
        data = r.read()
        return r.status, data, (time.perf_counter() - t0) * 1e3


def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(p * len(v)))]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--baseline", required=True)
    ap.add_argument("--candidate", required=True)
    ap.add_argument("--cycles", type=int, default=200)
    ap.add_argument("--bytes", type=int, default=256 * 1024)
    ap.add_argument("--dir", default="")
    a = ap.parse_args()
    header([sys.executable] + sys.argv)
    root = a.dir or tempfile.mkdtemp(prefix="sj-cycle-", dir=".")
    print(f"data directories under {os.path.abspath(root)}; result upload {a.bytes} bytes\n")
    servers = {"baseline": Srv(a.baseline, os.path.join(root, "baseline")),
               "candidate": Srv(a.candidate, os.path.join(root, "candidate"))}
    jobs = [{"phi": 0.8 + 1e-6 * i, "gamma_dot": 1e-2, "N": 16, "seed": i} for i in range(a.cycles)]
    times = {name: {k: [] for k in ("submit", "claim", "heartbeat", "result", "complete")}
             for name in servers}
    blob = os.urandom(a.bytes)
    for i in range(a.cycles):
        for name, s in servers.items():
            t = times[name]
            st, _, ms = s.call("POST", "/api/jobs", json.dumps(jobs[i]).encode())
            assert st == 201, st
            t["submit"].append(ms)
            st, body, ms = s.call("POST", "/api/worker/claim", json.dumps({"worker": "bench"}).encode())
            assert st == 200, st
            t["claim"].append(ms)
            c = json.loads(body)
            base, lease = f"/api/worker/jobs/{c['id']}", {"X-Lease": c["lease"]}
            st, _, ms = s.call("POST", base + "/heartbeat",
                               json.dumps({"progress": 0.5, "running": {"S": 1e-4}}).encode(), lease)
            assert st == 200, st
            t["heartbeat"].append(ms)
            st, _, ms = s.call("PUT", base + "/result", blob, lease, "application/x-hdf5")
            assert st == 204, st
            t["result"].append(ms)
            st, _, ms = s.call("POST", base + "/complete",
                               json.dumps({"summary": {"S": 1e-4, "P": 1e-3}, "series": []}).encode(),
                               lease)
            assert st == 200, st
            t["complete"].append(ms)
    print(f"{'call':<10} {'baseline median':>16} {'p99':>8} {'candidate median':>17} {'p99':>8} {'ratio':>7}")
    cyc = {}
    for k in ("submit", "claim", "heartbeat", "result", "complete"):
        b, c = times["baseline"][k], times["candidate"][k]
        print(f"{k:<10} {pct(b, .5):13.2f} ms {pct(b, .99):8.2f} {pct(c, .5):14.2f} ms {pct(c, .99):8.2f} "
              f"{pct(c, .5) / pct(b, .5):7.2f}")
    for name in servers:
        cyc[name] = [sum(x) for x in zip(*times[name].values())]
    print(f"{'cycle':<10} {pct(cyc['baseline'], .5):13.2f} ms {pct(cyc['baseline'], .99):8.2f} "
          f"{pct(cyc['candidate'], .5):14.2f} ms {pct(cyc['candidate'], .99):8.2f} "
          f"{pct(cyc['candidate'], .5) / pct(cyc['baseline'], .5):7.2f}")
    print(f"\n{a.cycles} cycles each; one cycle = submit + claim + heartbeat + upload + complete")
    for s in servers.values():
        s.proc.terminate()
        s.proc.wait()
    if not a.dir:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
