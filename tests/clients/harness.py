"""Real shearjam processes for the client tests: a shearjam-server on a free loopback port with a
temporary data directory (and optionally a token), shearjam-worker processes, and the worker
protocol's claim/fail calls for making a failed job the way a crashed engine reports one.

The build directory comes from SJ_BINARY_DIR (ctest sets it). Every wait has a deadline."""
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import unittest
import urllib.request

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.path.abspath(os.path.join(HERE, "..", ".."))
CLIENT_DIR = os.path.join(SOURCE_DIR, "clients", "python")
sys.path.insert(0, CLIENT_DIR)

BINARY_DIR = os.environ.get("SJ_BINARY_DIR", os.path.join(SOURCE_DIR, "build"))


def exe(rel):
    p = os.path.join(BINARY_DIR, rel)
    if not os.access(p, os.X_OK):
        raise RuntimeError(f"{p} not found: build it first (SJ_BINARY_DIR={BINARY_DIR})")
    return p


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(what, probe, seconds, interval=0.05):
    end = time.monotonic() + seconds
    while True:
        v = probe()
        if v:
            return v
        if time.monotonic() > end:
            raise AssertionError(f"timed out after {seconds} s waiting for {what}")
        time.sleep(interval)


class Service:
    """shearjam-server (+ workers) in a temporary directory; use as a context manager."""

    def __init__(self, name, token=None, port=None, lease_seconds=4, extra=()):
        self.name = name
        self.dir = tempfile.mkdtemp(prefix=f"sj-client-{name}-")
        self.token = token
        self.port = port
        self.lease_seconds = lease_seconds
        self.extra = list(extra)
        self.procs = []
        self.server = None

    @property
    def url(self):
        return f"http://127.0.0.1:{self.port}"

    @property
    def token_file(self):
        return os.path.join(self.dir, "token")

    def start(self):
        port_file = os.path.join(self.dir, "port")
        args = [exe("server/shearjam-server"), "--host", "127.0.0.1", "--port", str(self.port or 0),
                "--port-file", port_file, "--data", os.path.join(self.dir, "data"),
                "--lease-seconds", str(self.lease_seconds), "--fit-debounce", "0.2"] + self.extra
        if self.token:
            with open(self.token_file, "w") as f:
                f.write(self.token + "\n")
            args += ["--token-file", self.token_file]
        self.server = self._launch(args, "server.log")
        wait_for("the server's port file", lambda: self._port(port_file), 20)
        self.port = int(self._port(port_file))
        wait_for("the server's health check", self._healthy, 20)
        return self

    def _port(self, port_file):
        if self.server.poll() is not None:
            raise RuntimeError(f"shearjam-server exited early ({self.server.returncode}):\n{self.log('server.log')}")
        try:
            with open(port_file) as f:
                t = f.read().strip()
        except OSError:
            return None
        return t if t.isdigit() else None

    def _healthy(self):
        try:
            with urllib.request.urlopen(self.url + "/api/health", timeout=2) as r:
                return r.status == 200
        except OSError:
            return False

    def start_workers(self, n):
        for i in range(n):
            args = [exe("worker/shearjam-worker"), "--server", self.url, "--threads", "1", "--name",
                    f"{self.name}-w{i}", "--heartbeat", "1", "--idle-poll", "0.3"]
            if self.token:
                args += ["--token-file", self.token_file]
            self.procs.append(self._launch(args, f"worker{i}.log"))

    def _launch(self, args, log):
        out = open(os.path.join(self.dir, log), "ab")
        p = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        out.close()
        return p

    def log(self, name):
        try:
            with open(os.path.join(self.dir, name), errors="replace") as f:
                return f.read()
        except OSError:
            return ""

    def stop(self):
        for p in self.procs + ([self.server] if self.server else []):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()
        self.procs = []
        self.server = None

    def cleanup(self):
        self.stop()
        shutil.rmtree(self.dir, ignore_errors=True)

    def __enter__(self):
        return self.start()

    def __exit__(self, *exc):
        self.cleanup()

    # -- raw HTTP, independent of the client under test ----------------------------------------

    def call(self, method, path, body=None, headers=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        for k, v in (headers or {}).items():
            req.add_header(k, v)
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                raw = r.read()
                return r.status, (json.loads(raw) if raw else None)
        except urllib.error.HTTPError as e:
            raw = e.read()
            return e.code, (json.loads(raw) if raw else None)

    def fail_next_job(self, error="non-finite position of disk 3 at step 120 (client test: reported through /fail)"):
        """Claims the next queued job through the worker protocol and fails it for good."""
        status, lease = self.call("POST", "/api/worker/claim", {"worker": f"{self.name}-doomed"})
        if status != 200:
            raise AssertionError(f"claim answered {status}: {lease}")
        status, reply = self.call("POST", f"/api/worker/jobs/{lease['id']}/fail", {"error": error, "retry": False},
                                  {"X-Lease": lease["lease"]})
        if status != 200:
            raise AssertionError(f"fail answered {status}: {reply}")
        return lease["id"]


# Tiny jobs: milliseconds to a second each on one core.
SL = {"method": "sllod", "N": 32, "mu": 0.0, "strain_transient": 0.25, "strain_measure": 0.5, "series_blocks": 8}
QS = {"method": "qs", "N": 32, "mu": 0.0, "strain_transient": 0.02, "strain_measure": 0.08, "series_blocks": 8,
      "qs": {"dgamma": 1e-3, "relax": "fire"}}


class QueueCase(unittest.TestCase):
    """A real server and no workers: jobs stay where the test puts them (failed through /fail,
    cancelled, queued). Subclasses name their service with `service_name`."""

    service_name = "queue"

    def setUp(self):
        from shearjam_client import Client
        self.svc = Service(self.service_name).start()
        self.api = Client(self.svc.url)

    def tearDown(self):
        self.svc.cleanup()

    def submit_three(self):
        r = self.api.submit([dict(SL, phi=phi, gamma_dot=1e-2, campaign="q") for phi in (0.80, 0.82, 0.84)])
        return [j["id"] for j in r["jobs"]]


def run_cli(args, env=None, timeout=300):
    """Runs `python -m shearjam_client ARGS`; returns (exit status, stdout, stderr)."""
    e = dict(os.environ)
    e["PYTHONPATH"] = CLIENT_DIR + os.pathsep + e.get("PYTHONPATH", "")
    e.pop("SHEARJAM_SERVER", None)
    e.pop("SHEARJAM_TOKEN_FILE", None)
    e.update(env or {})
    p = subprocess.run([sys.executable, "-m", "shearjam_client"] + list(args), env=e, capture_output=True, text=True,
                       timeout=timeout, cwd=SOURCE_DIR)
    return p.returncode, p.stdout, p.stderr
