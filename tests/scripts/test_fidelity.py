"""scripts/fidelity --short: the model profiles against the ARGoS calibration figures.

CPFA_ARGOS: the parts of the bars it meets are asserted (16 robots: rank correlation and
median ratio), and the script's exit status must agree with the failures it lists; the
remaining departures are documented in docs/fidelity.md. IANT_ARGOS_*: every bar.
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
            run = subprocess.run([SCRIPT, "--reference", "cpfa-argos", "--short", "--bin", SIM,
                                  "--json", out],
                                 capture_output=True, text=True)
            self.assertIn(run.returncode, (0, 1), run.stderr)
            with open(out) as f:
                report = json.load(f)
        self.assertEqual(report["profile"], "own")
        settings = {s["robots"]: s for s in report["cpfa_argos"]["settings"]}
        self.assertEqual(sorted(settings), [16, 64])
        for s in settings.values():
            self.assertEqual(len(s["genomes"]), 12)
        self.assertGreaterEqual(settings[16]["rho"], 0.95)
        self.assertGreaterEqual(settings[16]["median_ratio"], 0.75)
        self.assertLessEqual(settings[16]["median_ratio"], 1.25)
        self.assertEqual(run.returncode == 1, bool(report["failures"]), run.stdout)
        self.assertIn("Spearman rho", run.stdout)

    def test_short_run_meets_every_iant_argos_bar(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "fidelity.json")
            run = subprocess.run([SCRIPT, "--reference", "iant-argos", "--short", "--bin", SIM,
                                  "--json", out], capture_output=True, text=True)
            with open(out) as f:
                report = json.load(f)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        self.assertEqual(report["failures"], [])
        settings = report["iant_argos"]["settings"]
        self.assertEqual(len(settings), 10)
        for s in settings:
            self.assertLessEqual(abs(s["ratio"] - 1), 0.25, s)
        self.assertEqual(len(report["iant_argos"]["mpfa_over_cpfa"]), 5)

    def test_a_missing_binary_is_a_clear_error(self):
        run = subprocess.run([SCRIPT, "--bin", "/nonexistent/forage-sim"],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertIn("not an executable forage-sim", run.stderr)


if __name__ == "__main__":
    unittest.main()
