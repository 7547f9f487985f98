"""scripts/fidelity --short: the CPFA_ARGOS profile against the ARGoS calibration figures.

The parts of the bars the profile meets are asserted (16 robots: rank correlation and
median ratio); the script's exit status must agree with the failures it lists. The
remaining departures are documented in docs/fidelity.md.
"""
import json
import os
import subprocess
import tempfile
import unittest

ROOT = os.environ["FORAGE_SOURCE"]
SIM = os.environ["FORAGE_SIM"]
SCRIPT = os.path.join(ROOT, "scripts/fidelity")


class FidelityTest(unittest.TestCase):
    def test_short_run_meets_the_16_robot_bars(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "fidelity.json")
            run = subprocess.run([SCRIPT, "--short", "--bin", SIM, "--json", out],
                                 capture_output=True, text=True)
            self.assertIn(run.returncode, (0, 1), run.stderr)
            with open(out) as f:
                report = json.load(f)
        self.assertEqual(report["profile"], "CPFA_ARGOS")
        settings = {s["robots"]: s for s in report["settings"]}
        self.assertEqual(sorted(settings), [16, 64])
        for s in settings.values():
            self.assertEqual(len(s["genomes"]), 12)
        self.assertGreaterEqual(settings[16]["rho"], 0.95)
        self.assertGreaterEqual(settings[16]["median_ratio"], 0.75)
        self.assertLessEqual(settings[16]["median_ratio"], 1.25)
        self.assertEqual(run.returncode == 1, bool(report["failures"]), run.stdout)
        self.assertIn("Spearman rho", run.stdout)

    def test_a_missing_binary_is_a_clear_error(self):
        run = subprocess.run([SCRIPT, "--bin", "/nonexistent/forage-sim"],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertIn("not an executable forage-sim", run.stderr)


if __name__ == "__main__":
    unittest.main()
