#!/usr/bin/env python3
"""deploy/k8s/: the manifests parse, their cross-references hold (selectors and labels, Service
ports and container ports, the StatefulSet's service and volume claim, secret names and keys,
the workers' server URL), and the containers' command lines run: the server's and the workers'
exactly as written, with only the cluster paths and the port mapped to this machine; the worker
claims and finishes a job with the Secret's token and exits 0 on SIGTERM, as a pod stop sends.

usage: test_k8s.py SOURCE_DIR BUILD_DIR
"""
import os
import shutil
import signal
import sys
import urllib.parse

import yaml

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import Api, Process, check, jobs_with_status, scratch, start_server, tiny_job, wait_until  # noqa: E402

src, build = sys.argv[1], sys.argv[2]
k8s = os.path.join(src, "deploy/k8s")

# --- parse -------------------------------------------------------------------------------
with open(os.path.join(k8s, "kustomization.yaml")) as f:
    kust = yaml.safe_load(f)
docs = []
for res in kust["resources"]:
    with open(os.path.join(k8s, res)) as f:
        docs += [d for d in yaml.safe_load_all(f) if d]
listed = set(kust["resources"])
on_disk = {n for n in os.listdir(k8s) if n.endswith(".yaml") and n != "kustomization.yaml"}
check(listed == on_disk, "kustomization lists %s, folder has %s" % (sorted(listed), sorted(on_disk)))

by_kind = {}
for d in docs:
    check("apiVersion" in d and "kind" in d and "name" in d.get("metadata", {}), "incomplete: %s" % d)
    by_kind.setdefault(d["kind"], {})[d["metadata"]["name"]] = d
for kind in ("Secret", "Service", "StatefulSet", "Deployment"):
    check(kind in by_kind, "no %s in deploy/k8s" % kind)
secrets, services = by_kind["Secret"], by_kind["Service"]
workloads = list(by_kind["StatefulSet"].values()) + list(by_kind["Deployment"].values())


def containers(w):
    return w["spec"]["template"]["spec"]["containers"]


# --- cross-references ----------------------------------------------------------------------
for w in workloads:
    name = w["metadata"]["name"]
    pod = w["spec"]["template"]
    labels = pod["metadata"]["labels"]
    sel = w["spec"]["selector"]["matchLabels"]
    check(all(labels.get(k) == v for k, v in sel.items()), "%s: selector %s vs labels %s" % (name, sel, labels))
    volumes = {v["name"]: v for v in pod["spec"].get("volumes", [])}
    claims = {c["metadata"]["name"] for c in w["spec"].get("volumeClaimTemplates", [])}
    for v in volumes.values():
        if "secret" in v:
            sname = v["secret"]["secretName"]
            check(sname in secrets, "%s: volume %s names Secret %s, not defined" % (name, v["name"], sname))
            keys = set(secrets[sname].get("stringData", {})) | set(secrets[sname].get("data", {}))
            for item in v["secret"].get("items", []):
                check(item["key"] in keys, "%s: Secret %s has no key %s" % (name, sname, item["key"]))
    for c in containers(w):
        for m in c.get("volumeMounts", []):
            check(m["name"] in volumes or m["name"] in claims,
                  "%s: mount %s has no volume or claim" % (name, m["name"]))
        for e in c.get("env", []):
            ref = e.get("valueFrom", {}).get("secretKeyRef")
            if ref:
                check(ref["name"] in secrets, "%s: env %s names Secret %s" % (name, e["name"], ref["name"]))

ss = list(by_kind["StatefulSet"].values())
check(len(ss) == 1 and ss[0]["spec"]["replicas"] == 1, "one server replica (one SQLite writer)")
server_ss = ss[0]
check(server_ss["spec"]["serviceName"] in services, "StatefulSet serviceName is not a Service")
server_c = containers(server_ss)[0]
server_args = server_c["args"]


def arg(args, flag):
    check(flag in args, "%s missing from %s" % (flag, args))
    return args[args.index(flag) + 1]


data_mount = [m for m in server_c["volumeMounts"] if m["mountPath"] == arg(server_args, "--data")]
check(data_mount and data_mount[0]["name"] in {c["metadata"]["name"] for c in server_ss["spec"]["volumeClaimTemplates"]},
      "--data is not on the StatefulSet's persistent volume claim")
ports = {p["name"]: p["containerPort"] for p in server_c["ports"]}
check(int(arg(server_args, "--port")) in ports.values(), "--port is not a containerPort")
for probe in ("readinessProbe", "livenessProbe"):
    check(server_c[probe]["httpGet"]["port"] in ports, "%s port is not a named container port" % probe)

svc_by_target = {}
for svc in services.values():
    selected = [w for w in workloads
                if all(w["spec"]["template"]["metadata"]["labels"].get(k) == v
                       for k, v in svc["spec"]["selector"].items())]
    check(selected == [server_ss], "Service %s selects %s" % (svc["metadata"]["name"], [w["metadata"]["name"] for w in selected]))
    for p in svc["spec"]["ports"]:
        t = p["targetPort"]
        check(t in ports or t in ports.values(), "Service targetPort %s is not a server port" % t)
        svc_by_target[(svc["metadata"]["name"], p["port"])] = svc


def mounted_secret_file(w, c, path):
    """The (secret name, key) that `path` resolves to inside container c, or None."""
    vols = {v["name"]: v for v in w["spec"]["template"]["spec"].get("volumes", [])}
    for m in c.get("volumeMounts", []):
        v = vols.get(m["name"], {})
        if "secret" in v and os.path.dirname(path) == m["mountPath"].rstrip("/"):
            for item in v["secret"].get("items", []):
                if item["path"] == os.path.basename(path):
                    return v["secret"]["secretName"], item["key"]
    return None


server_token = mounted_secret_file(server_ss, server_c, arg(server_args, "--token-file"))
check(server_token is not None, "the server's --token-file is not a mounted Secret key")
worker_dep = list(by_kind["Deployment"].values())[0]
worker_c = containers(worker_dep)[0]
worker_env = {e["name"]: e.get("value") for e in worker_c["env"]}
u = urllib.parse.urlparse(worker_env["SHEARJAM_SERVER"])
check((u.hostname, u.port) in svc_by_target, "workers' SHEARJAM_SERVER %s is no Service:port" % worker_env["SHEARJAM_SERVER"])
check(mounted_secret_file(worker_dep, worker_c, worker_env["SHEARJAM_TOKEN_FILE"]) == server_token,
      "workers read a different secret key than the server")
grace = worker_dep["spec"]["template"]["spec"].get("terminationGracePeriodSeconds", 30)
check(grace >= 60, "workers need time to checkpoint after SIGTERM (grace %s s)" % grace)
check("cpu" in worker_c["resources"].get("limits", {}), "workers' threads come from their CPU limit")

# --- run the containers' command lines ----------------------------------------------------------
tmp = scratch("k8s")
try:
    secret_name, key = server_token
    token = secrets[secret_name]["stringData"][key]
    os.makedirs(tmp + "/secret")
    with open(tmp + "/secret/" + key, "w") as f:
        f.write(token + "\n")
    # Cluster paths -> here; the image's executables -> the build tree. Nothing else changes.
    path_map = {os.path.dirname(arg(server_args, "--token-file")): tmp + "/secret",
                arg(server_args, "--data"): tmp + "/data",
                arg(server_args, "--web-root"): os.path.join(src, "web-ui")}
    exe = {"shearjam-server": build + "/server/shearjam-server",
           "shearjam-worker": build + "/worker/shearjam-worker"}

    def local(argv):
        out = [exe.get(argv[0], argv[0])]
        for a in argv[1:]:
            for cluster, here in path_map.items():
                if a == cluster or a.startswith(cluster + "/"):
                    a = here + a[len(cluster):]
            out.append(a)
        return out

    argv = local(server_c["command"] + server_args)
    argv[argv.index("--port") + 1] = "0"  # any free port, written to --port-file
    argv[argv.index("--host") + 1] = "127.0.0.1"
    argv += ["--port-file", tmp + "/port"]
    os.makedirs(tmp + "/data")
    server, url = start_server(argv, tmp + "/port", tmp + "/server.log")
    try:
        api = Api(url, token)
        check(api.post("/api/jobs", tiny_job(1))[0] == 201, "submit with the Secret's token")
        check(Api(url).post("/api/jobs", tiny_job(2))[0] == 401, "the server requires the token")
        env = {"PATH": "/usr/bin:/bin", "HOME": tmp}
        for e in worker_c["env"]:
            env[e["name"]] = e.get("value") or "pod-name"  # fieldRef: the pod's name
        env["SHEARJAM_SERVER"] = url
        env["SHEARJAM_TOKEN_FILE"] = tmp + "/secret/" + key
        # The pod's CPU limit becomes cgroup cpu.max there; here the same count comes through
        # the next source the worker reads.
        env["OMP_NUM_THREADS"] = str(int(str(worker_c["resources"]["limits"]["cpu"]).rstrip("m") or 1))
        worker = Process(local(worker_c["command"] + worker_c.get("args", [])), tmp + "/worker.log", env)
        try:
            wait_until(lambda: jobs_with_status(api, "done") == 1, 120, "the worker to finish the job")
            job = api.get("/api/jobs/1")[1]
            check(job["worker"] == "pod-name", "worker name from the pod: %s" % job["worker"])
            worker.signal(signal.SIGTERM)
            rc = worker.wait(30)
            check(rc == 0, "SIGTERM (pod stop): status %s\n%s" % (rc, worker.log()))
        finally:
            worker.stop()
    finally:
        server.stop()
    print("deploy/k8s: ok")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
