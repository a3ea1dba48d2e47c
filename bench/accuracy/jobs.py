"""Shared pieces of the accuracy benchmarks (bench/sl_accuracy, bench/qs_accuracy, bench/accuracy).

Each job is a real run of the local runner (`shearjam-worker run job.json`); its summary line is
kept in a JSON-lines cache next to the script, keyed by the job spec (which names every setting it
measures, so a changed default does not change its meaning) and stamped with the engine's sources
(the git trees of common/ and worker/ at HEAD; the output lists the stamps it used: delete the
cache after an engine change that matters), so a
rerun with more seeds or settings only runs what is missing and a table or plot can be redrawn from
the stored results (`--replot`). Wall times in the cache are those of the machine named in the
header of the run that made them.
"""
import datetime, hashlib, json, math, os, platform, shutil, statistics, subprocess, sys, tempfile, threading

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PYTHON = "/usr/bin/python3"  # Debian's, with numpy and matplotlib


def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


def header(title):
    """The lines every output starts with: what, when, where, how."""
    u = platform.uname()
    return [f"# {title}", "",
            f"- date: {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}",
            f"- machine: {u.system} {u.release} {u.machine}, CPU {cpu_model()}, {os.cpu_count()} cores"
            " (shared with other work: wall times are indicative)",
            f"- command: {' '.join([os.path.relpath(sys.argv[0], ROOT)] + sys.argv[1:])}",
            f"- engine: {git_describe()}"] + (
               ["- tables and plots redrawn from the cache (--replot); the jobs themselves ran earlier, on the machine"
                " above, with the command without --replot (CPU and wall columns are theirs)"]
               if "--replot" in sys.argv else []) + [""]


def git_describe():
    try:
        return subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def run_timed(cmd, work):
    """Runs cmd; returns (exit status, stdout, stderr, CPU seconds user + system of the process).
    CPU time is the cost measure that survives a shared machine; wall time does not."""
    with open(os.path.join(work, "stdout"), "w+") as out, open(os.path.join(work, "stderr"), "w+") as err:
        p = subprocess.Popen(cmd, stdout=out, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        return p.returncode, out.read(), err.read(), usage.ru_utime + usage.ru_stime


def engine_tree():
    """Git tree ids of the engine's sources at HEAD: results made by another engine are not reused."""
    try:
        return subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD:common", "HEAD:worker"],
                              capture_output=True, text=True, check=True).stdout.replace("\n", " ").strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


class Runner:
    """Runs jobs through the worker, caching their summaries in a JSON-lines file."""

    def __init__(self, build, cache_path, replot=False, log=sys.stderr):
        self.exe = os.path.join(build, "worker", "shearjam-worker")
        if not replot and not os.path.exists(self.exe):
            sys.exit(f"build {self.exe} first (cmake --build {build} --target shearjam-worker)")
        self.cache_path, self.replot, self.log = cache_path, replot, log
        self.cache, self.stamp, self.used = {}, {}, set()
        if os.path.exists(cache_path):
            with open(cache_path) as f:
                for line in f:
                    if line.strip():
                        rec = json.loads(line)
                        self.cache[rec["key"]] = rec["summary"]
                        self.stamp[rec["key"]] = rec.get("engine", "unknown")
        self.work = tempfile.mkdtemp(prefix="sj_acc_")
        self.lock = threading.Lock()

    def key(self, spec):
        return hashlib.sha1(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]

    def run(self, spec):
        k = self.key(spec)
        if k in self.cache:
            self.used.add(self.stamp[k])
            return self.cache[k]
        if self.replot:
            return None  # not measured yet: the table shows the row as missing
        work = tempfile.mkdtemp(dir=self.work)  # one folder per job: jobs may run side by side
        path = os.path.join(work, "job.json")
        with open(path, "w") as f:
            json.dump(spec, f)
        rc, stdout, stderr, cpu = run_timed([self.exe, "run", path, "--out", os.path.join(work, "r.h5")], work)
        shutil.rmtree(work, ignore_errors=True)
        if rc != 0:
            summary = {"failed": stderr.strip()[-400:]}
        else:
            summary = json.loads(stdout.strip().splitlines()[-1])
            summary["cpu_seconds"] = cpu
        with self.lock:
            self.cache[k] = summary
            self.stamp[k] = engine_tree()
            self.used.add(self.stamp[k])
            with open(self.cache_path, "a") as f:
                f.write(json.dumps({"key": k, "engine": self.stamp[k], "spec": spec, "summary": summary}) + "\n")
        print(f"  ran {json.dumps(spec, sort_keys=True)}: "
              f"{'FAILED' if 'failed' in summary else 'S=%.4g cpu=%.1fs wall=%.1fs' % (summary['S'], summary['cpu_seconds'], summary['wall_seconds'])}",
              file=self.log, flush=True)
        return summary


def engine_line(runner):
    return f"- engine sources of these results (git trees common/ worker/): {'; '.join(sorted(runner.used))}"


def ok(results):
    return [r for r in results if r is not None and "failed" not in r]


def seed_mean(values):
    """Mean over independent seeds and its standard error (0 with one seed)."""
    m = statistics.mean(values)
    return m, (statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else float("nan"))


def pooled_error(errs):
    """Error of the mean of independent estimates with the given (blocking) error bars."""
    return math.sqrt(sum(e * e for e in errs)) / len(errs)


def jammed_fraction(results):
    """Pooled jammed fraction over seeds with a 1-sigma binomial (Wilson) interval that uses the
    effective sample count: returns (fraction, lower, upper, n_effective)."""
    n = sum(r["jammed_samples"] for r in results)
    if n == 0:
        return float("nan"), float("nan"), float("nan"), 0.0
    p = sum(r["jammed_fraction"] * r["jammed_samples"] for r in results) / n
    n_eff = sum(r.get("jammed_samples_effective", r["jammed_samples"]) for r in results)
    z = 1.0
    centre = (p + z * z / (2 * n_eff)) / (1 + z * z / n_eff)
    half = z * math.sqrt(p * (1 - p) / n_eff + z * z / (4 * n_eff * n_eff)) / (1 + z * z / n_eff)
    return p, max(0.0, centre - half), min(1.0, centre + half), n_eff


def write_report(lines, md_path, plots=(), root=None):
    """Prints the report (with the plots it made, relative to root) and writes it to md_path."""
    if plots:
        lines = lines + ["Plots: " + ", ".join(os.path.relpath(p, root) if root and p.startswith(root) else p
                                               for p in plots), ""]
    text = "\n".join(lines)
    print(text)
    with open(md_path, "w") as f:
        f.write(text + "\n")
