"""scripts/fidelity --short: the model profiles against the ARGoS calibration figures.

CPFA_ARGOS: the parts of the bars it meets are asserted (16 robots: rank correlation and
median ratio), and the script's exit status must agree with the failures it lists; the
remaining departures are documented in docs/fidelity.md. IANT_ARGOS_*: every bar.
"""
import importlib.machinery
import importlib.util
import json
import os
import subprocess
import tempfile
import unittest

ROOT = os.environ["FORAGE_SOURCE"]
SIM = os.environ["FORAGE_SIM"]
SCRIPT = os.path.join(ROOT, "scripts/fidelity")


def load_script():
    loader = importlib.machinery.SourceFileLoader("fidelity", SCRIPT)
    module = importlib.util.module_from_spec(importlib.util.spec_from_loader("fidelity", loader))
    loader.exec_module(module)
    return module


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

    def test_the_seed_noise_figures(self):
        fidelity = load_script()
        values = list(range(20))
        self.assertEqual(fidelity.seed_p_value(values, [9, 10, 10]), 1.0)
        # Below every trial: only the triples of the four zeros are as far out (4 of C(23, 3)).
        self.assertAlmostEqual(fidelity.seed_p_value(values, [0, 0, 0]), 2 * 4 / 1771)
        self.assertAlmostEqual(fidelity.seed_p_value(values, [19, 19, 19]), 2 * 4 / 1771)
        # Calibrated: with both samples from one distribution, p < 0.05 at most 5 % of the time.
        rng = fidelity.numpy.random.default_rng(7)
        low = 0
        for _ in range(400):
            draws = rng.poisson(12, size=23).tolist()
            low += fidelity.seed_p_value(draws[:20], draws[20:]) < 0.05
        self.assertLessEqual(low, 0.05 * 400 + 2 * (0.05 * 0.95 * 400) ** 0.5)
        # Trials without spread: every split ranks and scales the genomes exactly.
        exact = fidelity.noise_ceiling([[g] * 12 for g in (1, 5, 9, 20)], 0.25, 0.95)
        self.assertEqual(exact["rho_median"], 1.0)
        self.assertEqual(exact["rho_meets_bar"], 1.0)
        self.assertEqual(exact["all_within"], 1.0)
        # Pure noise (every genome alike): no rank correlation to speak of, and the same
        # figures on every call (a fixed generator seed).
        noisy = fidelity.numpy.random.default_rng(1).integers(0, 10, size=(8, 12)).tolist()
        first = fidelity.noise_ceiling(noisy, 0.25, 0.85)
        self.assertEqual(first, fidelity.noise_ceiling(noisy, 0.25, 0.85))
        self.assertLess(abs(first["rho_median"]), 0.3)
        self.assertLess(first["rho_meets_bar"], 0.05)
        self.assertLess(first["all_within"], 0.05)
        # A trial seed that is low for every genome, as ARGoS's seed 3 is: drawn per trial
        # seed, not per genome, so it moves every genome's reference together.
        shared = [[g + (0 if k else -50) for k in range(12)] for g in (100, 110, 120, 130)]
        self.assertEqual(fidelity.noise_ceiling(shared, 0.25, 0.95)["rho_median"], 1.0)
        with self.assertRaises(ValueError):
            fidelity.noise_ceiling([[1, 2, 3], [1, 2]], 0.25, 0.95)

    def test_bad_arguments_are_refused_before_any_run(self):
        for args, message in [(["--trials", "0"], "at least 2 trials"),
                              (["--trials", "5", "--short"], "not allowed with"),
                              (["--json", "/nonexistent/dir/f.json"], "does not exist"),
                              (["--json", tempfile.gettempdir()], "is a directory"),
                              (["--bin", tempfile.gettempdir()], "not an executable")]:
            run = subprocess.run([SCRIPT] + args, capture_output=True, text=True, timeout=30)
            self.assertEqual(run.returncode, 2, args)
            self.assertIn(message, run.stderr, args)
            self.assertEqual(run.stdout, "", args)

    def test_a_failed_run_exits_2_not_1_which_means_a_figure_out_of_tolerance(self):
        run = subprocess.run([SCRIPT, "--reference", "iant-argos", "--trials", "2", "--bin", SIM,
                              "--set", "model.no_such_field=1"],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(run.returncode, 2, run.stdout)
        self.assertIn("no such field", run.stderr)

    def test_a_missing_binary_is_a_clear_error(self):
        run = subprocess.run([SCRIPT, "--bin", "/nonexistent/forage-sim"],
                             capture_output=True, text=True)
        self.assertNotEqual(run.returncode, 0)
        self.assertIn("not an executable forage-sim", run.stderr)


if __name__ == "__main__":
    unittest.main()
