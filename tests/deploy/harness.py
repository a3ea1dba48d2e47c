"""Real shearjam-server / worker processes on loopback for the deploy/ tests (standard library only).

Every wait has a deadline; every process started here is stopped by the caller's `finally`.
"""
import json
import os
import signal
import subprocess
import tempfile
import time
import urllib.error
import urllib.request


def wait_until(ok, seconds, what):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if ok():
            return
        time.sleep(0.05)
    if not ok():
        raise AssertionError("timed out after %gs waiting for %s" % (seconds, what))


class Api:
    def __init__(self, url, token=None):
        self.url, self.token = url, token

    def call(self, method, path, body=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                text = r.read().decode()
                return r.status, json.loads(text) if text else None
        except urllib.error.HTTPError as e:
            text = e.read().decode()
            try:
                return e.code, json.loads(text)
            except ValueError:
                return e.code, text
        except (urllib.error.URLError, ConnectionError):
            return 0, None

    def get(self, path):
        return self.call("GET", path)

    def post(self, path, body):
        return self.call("POST", path, body)


def tiny_job(seed, campaign="deploy"):
    """A job the engine finishes in well under a second."""
    return {"phi": 0.84, "gamma_dot": 1e-2, "N": 16, "seed": seed, "strain_transient": 0.05,
            "strain_measure": 0.1, "series_blocks": 8, "campaign": campaign}


def jobs_with_status(api, status):
    code, body = api.get("/api/jobs?status=" + status)
    return body.get("total", 0) if code == 200 else -1


class Process:
    """A child with stdout+stderr to a log file; killed at stop() if still running."""

    def __init__(self, argv, log, env=None):
        self.log_path = log
        self._log = open(log, "w")
        self.proc = subprocess.Popen(argv, stdout=self._log, stderr=subprocess.STDOUT, env=env)

    def signal(self, sig):
        self.proc.send_signal(sig)

    def wait(self, seconds):
        try:
            return self.proc.wait(timeout=seconds)
        except subprocess.TimeoutExpired:
            return None

    def stop(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=10)
        self._log.close()

    def log(self):
        with open(self.log_path) as f:
            return f.read()


def start_server(argv, port_file, log, env=None):
    """Starts `argv`, a shearjam-server command line that listens on port 0 and writes the port
    it got to `port_file`. Returns (Process, url)."""
    if os.path.exists(port_file):
        os.remove(port_file)
    p = Process(argv, log, env)
    wait_until(lambda: os.path.exists(port_file) and open(port_file).read().strip() != "", 20,
               "the server's port file (log: %s)" % log)
    url = "http://127.0.0.1:%d" % int(open(port_file).read())
    wait_until(lambda: Api(url).get("/api/health")[0] == 200, 20, "the server's /api/health")
    return p, url


def scratch(tag):
    return tempfile.mkdtemp(prefix="sj-deploy-%s-" % tag)


def check(cond, msg):
    if not cond:
        raise AssertionError(msg)
