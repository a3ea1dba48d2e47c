"""shearjam-campaign (python -m shearjam_client) as a user runs it, against a real server:
exit statuses, percentage and ETA while waiting, SHEARJAM_SERVER and SHEARJAM_TOKEN_FILE."""
import json
import os
import tempfile
import unittest

import harness
from harness import QS, SL, Service, run_cli


def write_campaign(directory, campaign):
    path = os.path.join(directory, f"{campaign['campaign']}.json")
    with open(path, "w") as f:
        json.dump(campaign, f)
    return path


class Cli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.svc = Service("cli").start()
        cls.svc.start_workers(2)
        cls.env = {"SHEARJAM_SERVER": cls.svc.url}
        cls.dir = tempfile.mkdtemp(prefix="sj-cli-")
        cls.file = write_campaign(cls.dir, {
            "campaign": "cli-tiny",
            "defaults": {"N": 32, "mu": 0.0},
            "sweeps": [dict(QS, phi={"linspace": [0.80, 0.86, 4]}, seed=[1, 2]),
                       dict(SL, phi=[0.82, 0.86], gamma_dot=1e-2)],
            "fits": [{"model": "jammed_fraction"}, {"model": "scaling", "case": "B"}]})

    @classmethod
    def tearDownClass(cls):
        cls.svc.cleanup()

    def test_1_submit_wait_fit(self):
        code, out, err = run_cli(["submit", self.file, "--wait", "--fit", "--poll", "0.3", "--timeout", "600"],
                                 self.env)
        self.assertEqual(code, 0, out + err)
        self.assertIn("campaign cli-tiny: 10 jobs, 10 new, 0 already known", out)
        self.assertIn("campaign cli-tiny: queued=0 running=0 done=10 failed=0 cancelled=0", out)
        progress = err.strip().splitlines()
        self.assertRegex(progress[-1], r"^cli-tiny 100\.0%  queued=0 done=10  done$")
        self.assertTrue(all(line.startswith("cli-tiny ") and "%" in line for line in progress), err)
        self.assertTrue(any(line.endswith(" ETA ?") or " ETA " in line for line in progress[:-1]), err)
        self.assertRegex(out, r"fit #\d+ jammed_fraction: ")
        # a second submission runs nothing new
        code, out, _ = run_cli(["submit", self.file], self.env)
        self.assertEqual((code, "10 jobs, 0 new, 10 already known" in out), (0, True), out)

    def test_2_status_jobs_points_fits(self):
        code, out, _ = run_cli(["status", self.file, "--json"], self.env)
        self.assertEqual(code, 0)
        self.assertEqual(json.loads(out)["counts"]["done"], 10)
        code, out, _ = run_cli(["jobs", "cli-tiny"], self.env)
        self.assertEqual(code, 0)
        self.assertIn("10 jobs", out)
        first_id = int(out.splitlines()[1].split()[0])
        code, out, _ = run_cli(["jobs", "--id", str(first_id)], self.env)
        self.assertEqual((code, json.loads(out)["id"]), (0, first_id))
        code, out, _ = run_cli(["points", "cli-tiny", "--method", "qs", "--format", "csv"], self.env)
        self.assertEqual(code, 0)
        self.assertEqual(len(out.strip().splitlines()), 1 + 4)
        code, out, _ = run_cli(["points", "cli-tiny", "--format", "json"], self.env)
        self.assertEqual(len(json.loads(out)), 6)
        code, out, _ = run_cli(["fits", "cli-tiny"], self.env)
        self.assertEqual(code, 0)
        self.assertIn("jammed_fraction", out)

    def test_3_failed_jobs_give_a_nonzero_exit(self):
        with Service("cli-fail") as svc:  # no workers: one job is failed through /fail, one stays queued
            env = {"SHEARJAM_SERVER": svc.url}
            path = write_campaign(self.dir, {"campaign": "doomed", "defaults": dict(SL, gamma_dot=1e-2),
                                             "sweeps": [{"phi": [0.80, 0.82]}]})
            self.assertEqual(run_cli(["submit", path], env)[0], 0)
            svc.fail_next_job()
            code, out, err = run_cli(["cancel", "doomed"], env)
            self.assertEqual(code, 0, err)
            self.assertIn("cancelled 1 jobs", out)
            code, out, err = run_cli(["wait", "doomed", "--poll", "0.2"], env)
            self.assertEqual(code, 2, out + err)
            self.assertIn("1 failed jobs", err)
            self.assertEqual(run_cli(["status", "doomed"], env)[0], 2)
            code, out, _ = run_cli(["jobs", "doomed", "--status", "failed"], env)
            self.assertIn("non-finite position of disk 3", out)

    def test_4_errors_exit_1_with_a_message(self):
        port = harness.free_port()
        code, _, err = run_cli(["status", "x", "--retries", "1"], {"SHEARJAM_SERVER": f"http://127.0.0.1:{port}"})
        self.assertEqual(code, 1)
        self.assertIn(f"cannot reach http://127.0.0.1:{port} after 2 attempts", err)
        self.assertIn("retry 1 in", err)
        bad = write_campaign(self.dir, {"campaign": "bad", "sweeps": [{"phi": {"linspace": [0.8, 0.9]}}]})
        code, _, err = run_cli(["submit", bad], self.env)
        self.assertEqual(code, 1)
        self.assertIn("sweeps[0].phi.linspace: must be [lo, hi, n]", err)
        refused = write_campaign(self.dir, {"campaign": "refused", "defaults": dict(SL, gamma_dot=1e-2),
                                            "sweeps": [{"phi": [0.8, 1.2]}]})
        code, _, err = run_cli(["submit", refused], self.env)
        self.assertEqual(code, 1)
        self.assertIn("HTTP 400", err)
        self.assertIn("(field jobs[1].phi)", err)

    def test_5_token_file_from_the_environment(self):
        with Service("cli-auth", token="cli-token") as svc:
            path = write_campaign(self.dir, {"campaign": "auth", "defaults": dict(SL, gamma_dot=1e-2),
                                             "sweeps": [{"phi": [0.80]}]})
            code, _, err = run_cli(["submit", path], {"SHEARJAM_SERVER": svc.url})
            self.assertEqual(code, 1)
            self.assertIn("HTTP 401", err)
            code, out, err = run_cli(["submit", path], {"SHEARJAM_SERVER": svc.url,
                                                        "SHEARJAM_TOKEN_FILE": svc.token_file})
            self.assertEqual(code, 0, err)
            self.assertIn("1 new", out)

    def test_6_dry_run_prints_the_specs(self):
        code, out, _ = run_cli(["submit", self.file, "--dry-run"])
        self.assertEqual(code, 0)
        specs = json.loads(out)
        self.assertEqual(len(specs), 10)
        self.assertEqual(specs[0]["qs"], {"dgamma": 1e-3, "relax": "fire"})


if __name__ == "__main__":
    unittest.main()
