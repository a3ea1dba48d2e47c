"""shearjam_client.Client against a real shearjam-server on loopback, with real workers where
jobs must finish (tiny jobs) and the worker protocol's /fail where a job must fail."""
import os
import threading
import unittest

import harness
from harness import QS, SL, QueueCase, Service
from shearjam_client import (BadRequest, Client, Conflict, ConnectionFailed, NotFound, Records, Unauthorized,
                             UnexpectedReply)

CAMPAIGN = {
    "campaign": "api-tiny",
    "defaults": {"mu": 0.0, "N": 32},
    "sweeps": [
        dict(SL, zip={"phi": [0.82, 0.86], "gamma_dot": [1e-2, 3e-3]}, seed=[1]),
        dict({k: v for k, v in QS.items() if k != "qs"}, **{"qs.dgamma": 1e-3, "qs.relax": "fire"},
             phi={"linspace": [0.80, 0.88, 5]}, N=[32, 64], seed=[1, 2]),
    ],
}
N_JOBS = 2 + 5 * 2 * 2


class WithWorkers(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.svc = Service("api").start()
        cls.svc.start_workers(2)
        cls.api = Client(cls.svc.url)
        cls.first = cls.api.submit(CAMPAIGN)
        cls.lines = []
        cls.final = cls.api.wait("api-tiny", progress=cls.lines.append, timeout=600, poll=0.5)

    @classmethod
    def tearDownClass(cls):
        cls.svc.cleanup()

    def test_submit_expands_the_campaign_and_a_resubmission_is_all_duplicates(self):
        self.assertEqual(self.first["campaign"], "api-tiny")
        self.assertEqual(len(self.first["jobs"]), N_JOBS)
        self.assertEqual(self.first["new"], N_JOBS)
        again = self.api.submit(CAMPAIGN)
        self.assertEqual((again["new"], again["duplicates"]), (0, N_JOBS))
        self.assertEqual([j["id"] for j in again["jobs"]], [j["id"] for j in self.first["jobs"]])

    def test_wait_reports_percentage_and_ends_with_every_job_done(self):
        self.assertEqual(self.final, {"queued": 0, "running": 0, "done": N_JOBS, "failed": 0, "cancelled": 0})
        self.assertTrue(self.lines, "no progress line")
        self.assertRegex(self.lines[-1], rf"^api-tiny 100\.0%  .*done={N_JOBS}.*  done$")
        self.assertTrue(all("%" in line for line in self.lines))

    def test_jobs_filters_and_pages(self):
        jobs = self.api.jobs(campaign="api-tiny")
        self.assertEqual(len(jobs), N_JOBS)
        self.assertEqual([j["id"] for j in jobs], sorted(j["id"] for j in jobs))
        self.assertEqual(len(self.api.jobs(campaign="api-tiny", status="done")), N_JOBS)
        self.assertEqual(self.api.jobs(campaign="api-tiny", status="failed"), [])
        self.assertEqual(len(self.api.jobs(campaign="api-tiny", limit=3)), 3)
        one = self.api.job(jobs[0]["id"])
        self.assertEqual(one["status"], "done")
        self.assertIn("steps", one["result"])
        self.assertEqual(self.api.jobs(campaign="no-such-campaign"), [])
        now = self.svc.call("GET", "/api/jobs?limit=1")[1]["now"]  # the server's clock
        self.assertEqual(self.api.jobs(campaign="api-tiny", since=now), [])  # nothing changed since
        self.assertEqual(len(self.api.jobs(campaign="api-tiny", since=0)), N_JOBS)

    def test_points_are_dicts_per_state_point(self):
        qs = self.api.points("api-tiny", method="qs", mu=0)
        self.assertIsInstance(qs, Records)
        self.assertEqual(len(qs), 10)  # 5 phi x 2 N, seeds averaged
        self.assertTrue(all(p["seeds"] == 2 and 0 <= p["jammed_fraction"] <= 1 for p in qs))
        sl = self.api.points("api-tiny", method="sllod")
        self.assertEqual(sorted((p["phi"], p["gamma_dot"]) for p in sl), [(0.82, 1e-2), (0.86, 3e-3)])
        csv = self.api.points_csv("api-tiny", method="qs", mu=0)
        self.assertTrue(csv.startswith("phi,gamma_dot,mu,N,S,S_err,P,P_err,jammed_fraction"))

    def test_to_dataframe_needs_pandas(self):
        pts = self.api.points("api-tiny", method="qs")
        try:
            import pandas  # noqa: F401
        except ImportError:
            with self.assertRaisesRegex(ImportError, "pandas"):
                pts.to_dataframe()
        else:
            self.assertEqual(len(pts.to_dataframe()), len(pts))

    def test_fit_and_fits(self):
        rec = self.api.fit("api-tiny", "jammed_fraction")
        self.assertEqual(rec["kind"], "jammed_fraction")
        self.assertEqual(rec["origin"], "user")
        fits = self.api.fits("api-tiny")
        self.assertIn(rec["id"], [f["id"] for f in fits["user"]])
        boot = self.api.fit("api-tiny", "jammed_fraction", bootstrap=4, poll=0.2)  # a task, polled to its end
        self.assertEqual(boot["kind"], "jammed_fraction")
        self.assertEqual(boot["request"].get("bootstrap"), 4)

    def test_http_errors_are_typed_and_name_the_field(self):
        with self.assertRaises(BadRequest) as e:
            self.api.submit([dict(SL, phi=0.84, gamma_dot=1e-2), dict(SL, phi=1.5, gamma_dot=1e-2)])
        self.assertEqual((e.exception.status, e.exception.field), (400, "jobs[1].phi"))
        with self.assertRaises(NotFound):
            self.api.job(99999)
        with self.assertRaises(BadRequest) as e:
            self.api.points("api-tiny", method="md")
        self.assertEqual(e.exception.field, "method")
        with self.assertRaises(Conflict):
            self.api.cancel(self.first["jobs"][0]["id"])  # done already
        with self.assertRaises(BadRequest) as e:
            self.api.fit("api-tiny", "no_such_model")
        self.assertEqual(e.exception.field, "model")

    def test_a_reply_of_another_shape_is_refused(self):
        from shearjam_client.client import _field
        with self.assertRaises(UnexpectedReply):
            _field(self.api.health(), "jobs", list, "GET /api/health")
        with self.assertRaises(UnexpectedReply):
            self.api.http.request("GET", "/api/jobs/1/result.h5")  # HDF5 bytes asked for as JSON


class Queue(QueueCase):
    service_name = "queue"

    def test_cancel_a_campaign_then_a_finished_job_conflicts(self):
        ids = self.submit_three()
        failed = self.svc.fail_next_job()
        replies = self.api.cancel("q")
        self.assertEqual(sorted(r["id"] for r in replies), [i for i in ids if i != failed])
        self.assertEqual({j["status"] for j in self.api.jobs("q") if j["id"] != failed}, {"cancelled"})
        with self.assertRaises(Conflict):
            self.api.cancel(failed)  # failed is final; cancelling a cancelled job again is no error
        self.assertEqual(self.api.cancel(ids[1]), [{"id": ids[1], "status": "cancelled"}])


class Auth(unittest.TestCase):
    def test_token_from_argument_or_environment(self):
        with Service("auth", token="s3cret-token") as svc:
            with self.assertRaises(Unauthorized) as e:
                Client(svc.url).submit(dict(SL, phi=0.8, gamma_dot=1e-2))
            self.assertEqual(e.exception.field, "Authorization")
            self.assertEqual(Client(svc.url).health()["ok"], True)  # reads stay open
            r = Client(svc.url, token="s3cret-token").submit(dict(SL, phi=0.8, gamma_dot=1e-2))
            self.assertEqual(r["new"], 1)
            env = {"SHEARJAM_SERVER": svc.url, "SHEARJAM_TOKEN_FILE": svc.token_file}
            old = {k: os.environ.get(k) for k in env}
            os.environ.update(env)
            try:
                r = Client.from_env().submit(dict(SL, phi=0.8, gamma_dot=1e-2))
            finally:
                for k, v in old.items():
                    if v is None:
                        os.environ.pop(k, None)
                    else:
                        os.environ[k] = v
            self.assertEqual(r["duplicates"], 1)


class Connection(unittest.TestCase):
    def test_unreachable_server_raises_after_the_retries(self):
        retries = []
        api = Client(f"http://127.0.0.1:{harness.free_port()}", retries=3, backoff=0.01,
                     on_retry=lambda n, d, e: retries.append(n))
        with self.assertRaises(ConnectionFailed) as e:
            api.jobs()
        self.assertEqual(e.exception.attempts, 4)
        self.assertEqual(retries, [1, 2, 3])

    def test_a_server_that_comes_up_while_retrying_answers(self):
        port = harness.free_port()
        svc = Service("late", port=port)
        started = threading.Event()

        def start_server(attempt, delay, error):
            if not started.is_set():
                started.set()
                svc.start()  # returns once the server answers its health check
        try:
            api = Client(f"http://127.0.0.1:{port}", retries=5, backoff=0.05, on_retry=start_server)
            r = api.submit(dict(SL, phi=0.8, gamma_dot=1e-2, campaign="late"))
            self.assertTrue(started.is_set())
            self.assertEqual(r["new"], 1)
        finally:
            svc.cleanup()


if __name__ == "__main__":
    unittest.main()
