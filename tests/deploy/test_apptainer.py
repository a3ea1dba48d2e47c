#!/usr/bin/env python3
"""deploy/apptainer/shearjam.def: its sections parse; %post builds and installs the three
executables; the %runscript, %apprun worker, %apprun server and %test bodies run as written
(sh, with the build tree's executables first on PATH in place of the image's /usr/local/bin):
the server app serves, the worker app works its queue and exits when idle, %test passes.
Apptainer itself is not installed here, so the image is not built.

usage: test_apptainer.py SOURCE_DIR BUILD_DIR
"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Api, Process, check, jobs_with_status, scratch, start_server, tiny_job  # noqa: E402

src, build = sys.argv[1], sys.argv[2]
with open(os.path.join(src, "deploy/apptainer/shearjam.def")) as f:
    text = f.read()

header, sections = {}, {}
current = None
for line in text.splitlines():
    m = re.match(r"^%(\w+)(?:\s+(\S+))?\s*$", line)
    if m:
        current = m.group(1) + (" " + m.group(2) if m.group(2) else "")
        check(current not in sections, "section %%%s twice" % current)
        sections[current] = []
    elif current is None:
        h = re.match(r"^(\w+):\s*(\S+)", line)
        if h:
            header[h.group(1)] = h.group(2)
    else:
        sections[current].append(line)
body = {k: "\n".join(v).strip() + "\n" for k, v in sections.items()}

check(header.get("Bootstrap") == "docker" and header.get("From", "").startswith("debian:12"),
      "Debian 12 base: %s" % header)
for s in ("files", "post", "runscript", "apprun worker", "apprun server", "test"):
    check(s in body, "no %%%s section" % s)
check(re.search(r"^\s*\.\s+/opt/shearjam/src\s*$", body["files"], re.M), "%files copies the checkout")
for exe in ("server/shearjam-server", "worker/shearjam-worker", "worker/shearjam"):
    check(exe in body["post"], "%%post installs %s" % exe)
check("scripts/install-deps.sh" in body["post"], "%post installs the dependencies the project's way")
check("SHEARJAM_TESTS=OFF" in body["post"], "%post builds without the test suite")

tmp = scratch("apptainer")
try:
    os.makedirs(tmp + "/bin")
    for exe in ("server/shearjam-server", "worker/shearjam-worker", "worker/shearjam"):
        os.symlink(os.path.join(build, exe), os.path.join(tmp, "bin", os.path.basename(exe)))
    env = {"PATH": tmp + "/bin:/usr/bin:/bin", "HOME": tmp}

    def sh(section, *args):
        return ["sh", "-c", body[section], "apptainer-" + section.replace(" ", "-")] + list(args)

    r = subprocess.run(sh("test"), env=env, capture_output=True, text=True, timeout=60)
    check(r.returncode == 0, "%%test failed: %s" % r.stderr)
    r = subprocess.run(sh("runscript", "--help"), env=env, capture_output=True, text=True, timeout=60)
    check(r.returncode == 0 and "usage: shearjam-worker" in r.stdout, "%%runscript --help: %s" % r.stdout)

    os.makedirs(tmp + "/data")
    server, url = start_server(sh("apprun server", "--port", "0", "--port-file", tmp + "/port",
                                  "--data", tmp + "/data"), tmp + "/port", tmp + "/server.log", env)
    try:
        api = Api(url)
        check(api.post("/api/jobs", {"jobs": [tiny_job(1), tiny_job(2)]})[0] == 201, "submit")
        worker = Process(sh("apprun worker", "serve", "--server", url, "--threads", "1",
                            "--exit-when-idle", "1"), tmp + "/worker.log", env)
        try:
            rc = worker.wait(120)
            check(rc == 0, "worker app: status %s\n%s" % (rc, worker.log()))
            check(jobs_with_status(api, "done") == 2, "both jobs done")
        finally:
            worker.stop()
    finally:
        server.stop()
    print("deploy/apptainer: ok")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
