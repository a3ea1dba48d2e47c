"""Percentage and ETA while waiting: pure functions of counts and time stamps."""
import unittest

import harness  # noqa: F401  (puts clients/python on sys.path)
from shearjam_client.progress import Eta, format_seconds, fraction_done, progress_line


class Progress(unittest.TestCase):
    def test_fraction_counts_finished_jobs_and_the_running_part(self):
        counts = {"queued": 5, "running": 2, "done": 2, "failed": 1, "cancelled": 0}
        self.assertAlmostEqual(fraction_done(counts, [0.5, 0.25]), (3 + 0.75) / 10)
        self.assertEqual(fraction_done({}, []), 1.0)

    def test_eta_from_the_rate_since_the_first_sample(self):
        eta = Eta()
        self.assertIsNone(eta.update(100.0, 0.2))
        self.assertIsNone(eta.update(110.0, 0.2))  # nothing moved: no estimate
        self.assertAlmostEqual(eta.update(120.0, 0.4), 20.0 * 0.6 / 0.2)

    def test_line_shows_percentage_counts_and_eta(self):
        line = progress_line("demo", {"queued": 3, "running": 1, "done": 6, "failed": 0, "cancelled": 0}, 0.625, 185)
        self.assertEqual(line, "demo  62.5%  queued=3 running=1 done=6  ETA 3m05s")
        self.assertTrue(progress_line("demo", {"done": 4}, 1.0, None).endswith("done"))
        self.assertEqual(format_seconds(None), "?")
        self.assertEqual(format_seconds(7300), "2h01m")


if __name__ == "__main__":
    unittest.main()
