"""docs/client.md's example script is clients/python/examples/phi_j_scan.py word for word, and
it runs to its end against a real server with real workers."""
import os
import re
import subprocess
import sys
import unittest

import harness
from harness import Service

EXAMPLE = os.path.join(harness.CLIENT_DIR, "examples", "phi_j_scan.py")


class DocsExample(unittest.TestCase):
    def test_docs_show_the_example_file(self):
        with open(os.path.join(harness.SOURCE_DIR, "docs", "client.md")) as f:
            doc = f.read()
        with open(EXAMPLE) as f:
            script = f.read()
        blocks = re.findall(r"```python\n(.*?)```", doc, re.S)
        self.assertIn(script, blocks)

    def test_example_runs(self):
        with Service("example") as svc:
            svc.start_workers(2)
            env = dict(os.environ, SHEARJAM_SERVER=svc.url, PYTHONPATH=harness.CLIENT_DIR)
            p = subprocess.run([sys.executable, EXAMPLE, "doc-example"], env=env, capture_output=True, text=True,
                               timeout=600)
            self.assertEqual(p.returncode, 0, p.stdout + p.stderr)
            self.assertIn("20 new jobs, 0 already known", p.stdout)
            self.assertEqual(len(re.findall(r"^N=\d+ +phi=0\.\d{3}  jammed fraction", p.stdout, re.M)), 10)
            self.assertRegex(p.stdout, r"fit #\d+ \((ok|failed)\): phi_J = ")
            self.assertIn("doc-example 100.0%", p.stderr)


if __name__ == "__main__":
    unittest.main()
