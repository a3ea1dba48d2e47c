"""The refinement plan on plain data: where it adds points, what it estimates they cost from
the measured throughput, and what the budget keeps."""
import unittest

import harness  # noqa: F401  (puts clients/python on sys.path)
from shearjam_client import refine

QS_FIELDS = {"method": "qs", "dt": 0.05, "strain_transient": 0.02, "strain_measure": 0.08, "series_blocks": 8,
             "qs": {"dgamma": 1e-3, "relax": "fire"}, "gamma_dot": 0.0, "mu": 0.0}
SL_FIELDS = {"method": "sllod", "dt": 0.05, "strain_transient": 0.25, "strain_measure": 0.5, "series_blocks": 8,
             "mu": 0.0}
SL_THROUGHPUT, QS_THROUGHPUT = 1e6, 2e6  # particle-steps per core-second the synthetic jobs "measured"


class Campaign:
    """Points and job records as the server gives them, built point by point."""

    def __init__(self):
        self.points, self.jobs = [], []

    def point(self, fields, protocol, N, phi, gamma_dot=0.0, f=None, seeds=(1, 2), threads=1):
        ids = []
        for seed in seeds:
            spec = dict(fields, N=N, phi=phi, gamma_dot=gamma_dot, seed=seed, campaign="c")
            strain = spec["strain_transient"] + spec["strain_measure"]
            if fields["method"] == "qs":
                steps, rate = strain * 1e4, QS_THROUGHPUT
            else:
                steps, rate = strain / (gamma_dot * spec["dt"]), SL_THROUGHPUT
            job_id = len(self.jobs) + 1
            self.jobs.append({"id": job_id, "status": "done", "spec": spec,
                              "result": {"steps": steps, "wall_seconds": steps * N / rate,
                                         "provenance": {"threads": threads}}})
            ids.append(job_id)
        self.points.append({"method": fields["method"], "protocol": protocol, "N": N, "phi": phi,
                            "gamma_dot": gamma_dot, "mu": 0.0, "jammed_fraction": f, "seed_values": list(seeds),
                            "jobs": ids})


def standard():
    c = Campaign()
    for phi, f in ((0.80, 0.0), (0.82, 0.2), (0.84, 0.8), (0.86, 1.0)):
        c.point(QS_FIELDS, "pq", 32, phi, f=f)
    for rate in (1e-2, 1e-3):
        for phi in (0.80, 0.82, 0.84, 0.86):
            c.point(SL_FIELDS, "ps", 32, phi, gamma_dot=rate, seeds=(1,))
    return c


def summary(plan):
    return [(cand.reason, cand.method, cand.phi, cand.gamma_dot) for cand in plan.candidates]


class Plan(unittest.TestCase):
    def test_proposals_at_the_crossing_around_phi_j_and_at_a_lower_rate(self):
        c = standard()
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        got = summary(p)
        self.assertEqual(got[0], ("crossing", "qs", 0.83, 0.0))
        qs_near = sorted(phi for r, m, phi, _ in got if r == "phi_J" and m == "qs")
        self.assertEqual(qs_near, [0.81, 0.85])  # 0.83 is the crossing already
        for rate in (1e-2, 1e-3):
            self.assertEqual(sorted(phi for r, m, phi, g in got if r == "phi_J" and m == "sllod" and g == rate),
                             [0.81, 0.83, 0.85])
        lower = sorted(phi for r, m, phi, g in got if r == "lower rate")
        self.assertEqual(lower, [0.82, 0.84, 0.86])  # the three phi values nearest phi_J
        self.assertTrue(all(g == 1e-4 for r, _, _, g in got if r == "lower rate"))  # 1e-3 / (1e-2 / 1e-3)
        self.assertTrue(all(cand.chosen for cand in p.candidates))

    def test_new_specs_copy_their_neighbours_protocol_and_seeds(self):
        c = standard()
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        crossing = p.candidates[0]
        self.assertEqual([s["seed"] for s in crossing.specs], [1, 2])
        for s in crossing.specs:
            self.assertEqual({k: v for k, v in s.items() if k not in ("phi", "seed")},
                             dict(QS_FIELDS, N=32, gamma_dot=0.0, campaign="c"))

    def test_cost_comes_from_the_measured_throughput(self):
        c = standard()
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        lower = next(cand for cand in p.candidates if cand.reason == "lower rate")
        steps = 0.75 / (1e-4 * 0.05)
        self.assertAlmostEqual(lower.core_hours, 32 * steps / SL_THROUGHPUT / 3600, delta=1e-12)
        self.assertEqual(lower.basis, "measured")
        crossing = p.candidates[0]
        self.assertAlmostEqual(crossing.core_hours, 2 * 32 * 0.1 * 1e4 / QS_THROUGHPUT / 3600, delta=1e-12)

    def test_threads_from_provenance_count_as_cores(self):
        c = Campaign()
        for phi, f in ((0.80, 0.0), (0.84, 1.0)):
            c.point(QS_FIELDS, "pq", 32, phi, f=f, threads=4)
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.82)
        # the same wall time on 4 threads is 4 times the core-seconds: throughput per core / 4
        self.assertAlmostEqual(p.candidates[0].core_hours, 2 * 32 * 0.1 * 1e4 / (QS_THROUGHPUT / 4) / 3600,
                               delta=1e-12)

    def test_budget_keeps_tiers_in_order_and_skips_what_does_not_fit(self):
        c = standard()
        everything = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        lower = [cand for cand in everything.candidates if cand.reason == "lower rate"]
        budget = everything.core_hours - sum(cand.core_hours for cand in lower) + lower[0].core_hours * 1.5
        p = refine.plan("c", budget, c.points, c.jobs, phi_J=0.835)
        self.assertLessEqual(p.core_hours, budget)
        chosen = [cand.reason for cand in p.candidates if cand.chosen]
        self.assertEqual(chosen.count("lower rate"), 1)
        self.assertEqual(len(chosen), len(everything.candidates) - 2)
        tiers = [cand.tier for cand in p.candidates]
        self.assertEqual(tiers, sorted(tiers))
        for tier in set(tiers):
            costs = [cand.core_hours for cand in p.candidates if cand.tier == tier]
            self.assertEqual(costs, sorted(costs))

    def test_a_tiny_budget_chooses_nothing(self):
        c = standard()
        p = refine.plan("c", 1e-12, c.points, c.jobs, phi_J=0.835)
        self.assertEqual(p.specs, [])
        self.assertGreater(len(p.candidates), 0)

    def test_existing_jobs_are_not_proposed_again(self):
        c = standard()
        queued = dict(c.jobs[0]["spec"], phi=0.83, seed=1)
        c.jobs.append({"id": 999, "status": "queued", "spec": queued})
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        self.assertEqual([s["seed"] for s in p.candidates[0].specs], [2])

    def test_phi_j_from_the_qs_crossing_when_no_fit_gives_one(self):
        c = standard()
        p = refine.plan("c", 100.0, c.points, c.jobs)
        self.assertAlmostEqual(p.phi_J, 0.82 + 0.3 / 0.6 * 0.02)
        self.assertEqual(p.phi_J_from, "QS crossing of the largest N")

    def test_intervals_below_min_dphi_are_not_split(self):
        c = Campaign()
        for phi, f in ((0.8400, 0.0), (0.8401, 1.0)):
            c.point(QS_FIELDS, "pq", 32, phi, f=f)
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.84005, min_dphi=1e-4)
        self.assertEqual(p.candidates, [])
        self.assertTrue(p.notes)

    def test_phi_j_from_fits_takes_a_converged_jammed_fraction_fit(self):
        fits = {"fits": [{"id": 3, "kind": "scaling/B", "status": "ok", "result": {"params": {"phi_J": {"value": 0.9}}}},
                         {"id": 2, "kind": "jammed_fraction", "status": "ok",
                          "result": {"params": {"phi_J": {"value": 0.8412}}}}]}
        self.assertEqual(refine.phi_j_from_fits(fits), (0.8412, "fit #2"))
        fits["fits"][1]["status"] = "failed"
        self.assertEqual(refine.phi_j_from_fits(fits), (None, None))

    def test_without_measurements_the_throughput_is_assumed_and_said(self):
        c = standard()
        for j in c.jobs:
            del j["result"]["wall_seconds"]
        p = refine.plan("c", 100.0, c.points, c.jobs, phi_J=0.835)
        self.assertTrue(all(cand.basis == "assumed throughput" for cand in p.candidates))


if __name__ == "__main__":
    unittest.main()
