#!/usr/bin/env python3
"""deploy/slurm/workers.sbatch run as it stands (bash, outside Slurm) against a real server on
loopback, with the environment Slurm would give an array task: it works the queue under the
array task's name and thread count and exits 0 when idle; the time limit it derives from the
allocation (SLURM_JOB_END_TIME, or squeue's time-left field) ends it with status 3.

usage: test_sbatch.py SOURCE_DIR BUILD_DIR
"""
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Api, Process, check, jobs_with_status, scratch, start_server, tiny_job, wait_until  # noqa: E402

src, build = sys.argv[1], sys.argv[2]
script = os.path.join(src, "deploy/slurm/workers.sbatch")
tmp = scratch("sbatch")
os.makedirs(tmp + "/data")
server, url = start_server([build + "/server/shearjam-server", "--port", "0", "--port-file",
                            tmp + "/port", "--data", tmp + "/data"], tmp + "/port", tmp + "/server.log")
api = Api(url)


def slurm_env(**extra):
    env = {"PATH": "/usr/bin:/bin", "HOME": tmp, "SHEARJAM_SERVER": url,
           "SHEARJAM_WORKER": build + "/worker/shearjam-worker",
           "SLURM_JOB_ID": "4243", "SLURM_ARRAY_JOB_ID": "4242", "SLURM_ARRAY_TASK_ID": "7",
           "SLURM_CPUS_PER_TASK": "1"}
    env.update(extra)
    return env


def run_script(env, log, seconds):
    p = Process(["bash", script], log, env)
    rc = p.wait(seconds)
    p.stop()
    return rc, p.log()


try:
    # 1. Three jobs, an allocation with ten minutes left: all done by this task, then idle -> 0.
    for seed in range(3):
        code, body = api.post("/api/jobs", tiny_job(seed))
        check(code == 201, "submit: %s %s" % (code, body))
    rc, log = run_script(slurm_env(SLURM_JOB_END_TIME=str(int(time.time()) + 600),
                                   SHEARJAM_EXIT_WHEN_IDLE="1"), tmp + "/w1.log", 120)
    check(rc == 0, "idle exit: status %s\n%s" % (rc, log))
    check(jobs_with_status(api, "done") == 3, "all jobs done: %s" % (api.get("/api/jobs"),))
    for job in api.get("/api/jobs")[1]["jobs"]:
        check(job["worker"] == "slurm-4242_7", "array task's name: %s" % job["worker"])
        check(job["result"]["provenance"]["threads"] == 1, "threads from SLURM_CPUS_PER_TASK")
    check("1 threads (from SLURM_CPUS_PER_TASK)" in log, log)

    # 2. 64 s left, 60 s kept for the hand-back: a 4 s time limit, which ends an idle worker
    #    that would otherwise wait 100 s for work, with status 3.
    rc, log = run_script(slurm_env(SLURM_JOB_END_TIME=str(int(time.time()) + 64),
                                   SHEARJAM_EXIT_WHEN_IDLE="100"), tmp + "/w2.log", 60)
    check(rc == 3, "time limit from SLURM_JOB_END_TIME: status %s\n%s" % (rc, log))
    check("time limit reached" in log, log)

    # 3. The same from squeue's time-left field (older Slurm without SLURM_JOB_END_TIME).
    #    squeue cannot run here: a stand-in prints what squeue -o %L prints.
    os.makedirs(tmp + "/bin")
    with open(tmp + "/bin/squeue", "w") as f:
        f.write("#!/bin/sh\necho 00:01:04\n")
    os.chmod(tmp + "/bin/squeue", 0o755)
    rc, log = run_script(slurm_env(PATH=tmp + "/bin:/usr/bin:/bin", SHEARJAM_EXIT_WHEN_IDLE="100"),
                         tmp + "/w3.log", 60)
    check(rc == 3, "time limit from squeue: status %s\n%s" % (rc, log))

    # 4. Less left than the margin: the task does not start a worker.
    rc, log = run_script(slurm_env(SLURM_JOB_END_TIME=str(int(time.time()) + 30)), tmp + "/w4.log", 30)
    check(rc == 3 and "not starting" in log, "status %s\n%s" % (rc, log))

    # 5. Without SHEARJAM_SERVER the script says what is missing.
    env = slurm_env()
    del env["SHEARJAM_SERVER"]
    rc, log = run_script(env, tmp + "/w5.log", 30)
    check(rc != 0 and "SHEARJAM_SERVER" in log, "status %s\n%s" % (rc, log))
    print("workers.sbatch: ok")
finally:
    server.stop()
    shutil.rmtree(tmp, ignore_errors=True)
