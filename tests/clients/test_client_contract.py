"""The client's side of the queue additions (docs/service.md): POST /api/jobs/{id}/requeue behind
retry(), and {"jobs": [...], "priority": P} behind submit(priority=) and refine. These fail
against a server without them."""
import unittest

from harness import SL, QueueCase
from shearjam_client import Conflict, NotFound


class Queue(QueueCase):
    service_name = "contract"

    def test_retry_requeues_failed_and_cancelled_jobs(self):
        ids = self.submit_three()
        failed = self.svc.fail_next_job()
        self.assertEqual(self.api.job(failed)["status"], "failed")
        self.api.cancel(ids[2])
        replies = self.api.retry("q")  # a campaign: its failed jobs
        self.assertEqual(replies, [{"id": failed, "status": "queued"}])
        job = self.api.job(failed)
        self.assertEqual((job["status"], job["attempts"], job["error"]), ("queued", 0, None))
        self.assertEqual(self.api.retry(ids[2]), [{"id": ids[2], "status": "queued"}])  # cancelled, by id
        with self.assertRaises(Conflict):
            self.api.retry(ids[1])  # queued: nothing to retry
        with self.assertRaises(NotFound):
            self.api.retry(99999)

    def test_priority_is_sent_and_claimed_first(self):
        low = self.api.submit([dict(SL, phi=0.80, gamma_dot=1e-2, campaign="p")])["jobs"][0]["id"]
        high = self.api.submit([dict(SL, phi=0.82, gamma_dot=1e-2, campaign="p")], priority=5)["jobs"][0]["id"]
        self.assertEqual((self.api.job(low)["priority"], self.api.job(high)["priority"]), (0, 5))
        status, lease = self.svc.call("POST", "/api/worker/claim", {"worker": "t"})
        self.assertEqual((status, lease["id"]), (200, high))



if __name__ == "__main__":
    unittest.main()
