"""shearjam-campaign refine end to end: a tiny campaign run by real workers, then the plan the CLI
makes from the server's points, fits and job records, and (test_submit) the new jobs submitted
at a priority and run. test_submit needs {"jobs", "priority"} of contracts.md (helper "store")."""
import json
import os
import unittest

from harness import QS, SL, Service, run_cli
from shearjam_client import Client, refine

CAMPAIGN = {
    "campaign": "refine-tiny",
    "defaults": {"mu": 0.0},
    "sweeps": [dict(QS, N=[32, 64], phi={"linspace": [0.80, 0.88, 5]}, seed=[1, 2]),
               dict(SL, N=32, phi={"linspace": [0.80, 0.88, 5]}, gamma_dot=[1e-2, 3e-3], seed=[1])],
}


class Refine(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.svc = Service("refine").start()
        cls.svc.start_workers(2)
        cls.api = Client(cls.svc.url)
        cls.api.submit(CAMPAIGN)
        counts = cls.api.wait("refine-tiny", progress=False, timeout=600, poll=0.3)
        assert counts["done"] == 30, counts
        cls.env = {"SHEARJAM_SERVER": cls.svc.url}

    @classmethod
    def tearDownClass(cls):
        cls.svc.cleanup()

    def plan(self, budget, *extra):
        code, out, err = run_cli(["refine", "refine-tiny", "--budget", str(budget), "--json"] + list(extra), self.env)
        self.assertEqual(code, 0, err)
        return json.loads(out[:out.rindex("}") + 1]), out

    def test_plan(self):
        plan, _ = self.plan(1.0, "--dry-run", "--phi-j", "0.845")
        self.assertEqual((plan["phi_J"], plan["phi_J_from"]), (0.845, "--phi-j"))
        cands = plan["candidates"]
        # crossings: wherever the measured jammed fraction of one N passes 1/2 between neighbours
        qs = self.api.points("refine-tiny", method="qs")
        expected = set()
        for n in (32, 64):
            rows = sorted((p["phi"], p["jammed_fraction"]) for p in qs if p["N"] == n)
            for (a, fa), (b, fb) in zip(rows, rows[1:]):
                if min(fa, fb) < 0.5 <= max(fa, fb):
                    expected.add((n, round((a + b) / 2, 10)))
        got = {(c["N"], c["phi"]) for c in cands if c["reason"] == "crossing"}
        self.assertEqual(got, expected)
        # around phi_J = 0.845 (between 0.84 and 0.86): 0.83, 0.85, 0.87 for every SLLOD rate
        for rate in (1e-2, 3e-3):
            self.assertTrue({0.83, 0.85, 0.87} <= {c["phi"] for c in cands if c["method"] == "sllod"
                                                   and c["gamma_dot"] == rate and c["reason"] == "phi_J"})
        lower = [c for c in cands if c["reason"] == "lower rate"]
        self.assertEqual({c["gamma_dot"] for c in lower}, {0.0009})  # 3e-3 / (1e-2 / 3e-3)
        self.assertEqual(sorted(c["phi"] for c in lower), [0.82, 0.84, 0.86])
        self.assertTrue(all(c["basis"] == "measured" for c in cands))
        self.assertTrue(all(c["chosen"] for c in cands))
        self.assertEqual(len(plan["specs"]), sum(c["jobs"] for c in cands))
        # a budget below the total keeps the cheapest of the first tiers and stays within it
        total = plan["core_hours"]
        half, _ = self.plan(total / 2, "--dry-run", "--phi-j", "0.845")
        self.assertLessEqual(half["core_hours"], total / 2)
        self.assertLess(len(half["specs"]), len(plan["specs"]))
        # without --phi-j: the campaign's converged jammed_fraction fit, else the QS crossing
        auto, _ = self.plan(1.0, "--dry-run")
        from_fit, source = refine.phi_j_from_fits(self.api.fits("refine-tiny"))
        if from_fit is not None:
            self.assertEqual((auto["phi_J"], auto["phi_J_from"]), (from_fit, source))
        else:
            self.assertEqual(auto["phi_J_from"], "QS crossing of the largest N")
            self.assertAlmostEqual(auto["phi_J"], refine.estimate_phi_j(qs))
        # a campaign file's "refine" object gives the defaults of the flags
        path = os.path.join(self.svc.dir, "refine-tiny.json")
        with open(path, "w") as f:
            json.dump(dict(CAMPAIGN, refine={"priority": 3, "min_dphi": 0.5}), f)
        code, out, err = run_cli(["refine", path, "--budget", "1", "--dry-run", "--json"], self.env)
        self.assertEqual(code, 0, err)
        from_file = json.loads(out)
        self.assertEqual(from_file["priority"], 3)
        self.assertFalse([c for c in from_file["candidates"] if c["reason"] != "lower rate"])  # no split < 1.0
        # the dry runs submitted nothing
        self.assertEqual(self.api.counts("refine-tiny")["done"], 30)
        self.assertEqual(len(self.api.jobs("refine-tiny")), 30)

    def test_submit(self):
        plan, out = self.plan(1.0, "--phi-j", "0.845", "--priority", "7")
        self.assertIn(f"submitted {len(plan['specs'])} jobs at priority 7", out)
        new = [j for j in self.api.jobs("refine-tiny") if j["id"] > 30]
        self.assertEqual(len(new), len(plan["specs"]))
        self.assertEqual({j["priority"] for j in new}, {7})
        counts = self.api.wait("refine-tiny", progress=False, timeout=600, poll=0.3)
        self.assertEqual(counts["done"], 30 + len(new))
        # run again: the points just added are not proposed again
        again, _ = self.plan(1.0, "--dry-run", "--phi-j", "0.845")
        submitted = {json.dumps({k: v for k, v in s.items()}, sort_keys=True) for s in plan["specs"]}
        self.assertFalse(submitted & {json.dumps(s, sort_keys=True) for s in again["specs"]})


if __name__ == "__main__":
    unittest.main()
