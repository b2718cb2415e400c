"""examples/python/dqn_shared.py runs end to end on a tiny budget (issue 16): it trains on
sert.VectorEnv, evaluates its network, and prints it beside `sert eval` and the greedy
planner on the same episodes."""

import os
import re
import subprocess
import sys
import unittest

from helpers import HAVE_SERT, SOURCE_DIR, needs_module

SCRIPT = os.path.join(SOURCE_DIR, "examples", "python", "dqn_shared.py")


@needs_module
class DqnSharedExampleTest(unittest.TestCase):
    def test_tiny_budget(self):
        p = subprocess.run(
            [sys.executable, SCRIPT, "--total-steps", "40", "--learning-starts", "10",
             "--num-envs", "2", "--batch-size", "16", "--eval-episodes", "3"],
            capture_output=True, text=True, timeout=600, env=dict(os.environ))
        self.assertEqual(p.returncode, 0, p.stderr)
        rows = {}
        for line in p.stdout.splitlines():
            m = re.match(r"\s+(.+?)\s+([\d.]+)%\s+([\d.]+) s$", line)
            if m:
                rows[m.group(1)] = (float(m.group(2)), float(m.group(3)))
        self.assertEqual(len(rows), 3, p.stdout)
        self.assertIn("dqn_shared.py (this script)", rows)
        # The committed model and the greedy planner succeed on every one of these episodes.
        self.assertEqual(rows["sert simulate --planner greedy"][0], 100.0)
        self.assertTrue(any(k.startswith("sert eval --run") and v[0] == 100.0
                            for k, v in rows.items()), rows)


if __name__ == "__main__":
    unittest.main()
