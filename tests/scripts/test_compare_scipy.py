#!/usr/bin/python3
"""forage-sim compare against scipy: the paired t-test, its 95 % interval and
the Wilcoxon signed-rank test recomputed by scipy.stats from the counts the
report itself lists (deliveries, or pickups under model.fitness_count =
PICKUPS), for pairs of genomes that differ a lot, a little and not at all.
Also checks that the pairs share their placements (the same trial seeds) and
that the report's schema and 64-bit seeds are as documented.

Needs FORAGE_BIN (the directory of forage-sim) and FORAGE_SOURCE.
"""

import json
import math
import os
import subprocess
import tempfile
import unittest
import warnings

import numpy as np
from scipy import stats

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
CONFIG = os.path.join(SOURCE, "tests/data/tiny_cpfa.textproto")

GENOMES = {
    "default": "pss: 0.504 prn: 0.001 usv: 0.1222 risd: 0.28 rsf: 4.27 rlp: 3.75 rpd: 0.03",
    "near": "pss: 0.55 prn: 0.002 usv: 0.13 risd: 0.3 rsf: 4 rlp: 3.5 rpd: 0.04",
    "poor": "pss: 0.05 prn: 0.04 usv: 1.2 risd: 1.5 rsf: 0.5 rlp: 0.5 rpd: 0.9",
}


class CompareAgainstScipy(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="forage-compare-")
        cls.files = {}
        for name, text in GENOMES.items():
            path = os.path.join(cls.tmp.name, name + ".textproto")
            with open(path, "w") as f:
                f.write(text + "\n")
            cls.files[name] = path

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def compare(self, a, b, trials, *extra, text=False):
        out = subprocess.run([os.path.join(BIN, "forage-sim"), "compare", CONFIG, "--genome",
                              self.files[a], "--genome", self.files[b], "--trials", str(trials),
                              *extra, *([] if text else ["--json"])],
                             check=True, capture_output=True, text=True).stdout
        return out if text else json.loads(out)

    def check_against_scipy(self, report):
        count = report["fitness_count"]  # "deliveries" or "pickups"
        a = np.array([p[count + "_a"] for p in report["trials"]], dtype=float)
        b = np.array([p[count + "_b"] for p in report["trials"]], dtype=float)
        d = a - b
        n = len(d)
        diff = report["difference"]
        self.assertAlmostEqual(diff["mean"], d.mean(), places=12)
        self.assertAlmostEqual(diff["sd"], d.std(ddof=1), places=12)
        self.assertAlmostEqual(report["a"][count]["mean"], a.mean(), places=12)
        self.assertAlmostEqual(report["b"][count]["sd"], b.std(ddof=1), places=12)
        half = stats.t.ppf(0.975, n - 1) * d.std(ddof=1) / math.sqrt(n)
        # The t quantile: Boost.Math against scipy's stdtrit, equal to about 1e-9.
        self.assertAlmostEqual(diff["ci95_low"], d.mean() - half, places=7)
        self.assertAlmostEqual(diff["ci95_high"], d.mean() + half, places=7)
        t = report["paired_t_test"]
        self.assertEqual(t["df"], n - 1)
        if d.std(ddof=1) > 0:
            ref = stats.ttest_rel(a, b)
            self.assertAlmostEqual(t["t"], ref.statistic, places=9)
            self.assertAlmostEqual(t["p"], ref.pvalue, places=9)
        w = report["wilcoxon"]
        if w["method"] == "none":
            self.assertTrue(np.all(d == 0))
            self.assertNotIn("p", w)
            return
        method = "exact" if w["method"] == "exact" else "approx"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # scipy warns about zeros and small samples
            ref = stats.wilcoxon(a, b, method=method)
        self.assertEqual(w["zero_differences"], int(np.sum(d == 0)))
        self.assertAlmostEqual(w["w"], ref.statistic, places=9)
        self.assertAlmostEqual(w["p"], ref.pvalue, places=9)

    def test_a_clear_difference(self):
        report = self.compare("default", "poor", 24)
        self.check_against_scipy(report)
        self.assertGreater(report["difference"]["ci95_low"], 0)  # the default genome forages better

    def test_a_small_difference(self):
        self.check_against_scipy(self.compare("default", "near", 30))

    def test_a_genome_against_itself(self):
        report = self.compare("near", "near", 6)
        self.check_against_scipy(report)
        self.assertEqual(report["difference"]["mean"], 0)
        self.assertEqual(report["paired_t_test"]["p"], 1)

    def test_pickups_are_compared_when_the_config_scores_pickups(self):
        pickups = self.compare("default", "poor", 12, "--set", "model.fitness_count=PICKUPS")
        self.assertEqual(pickups["fitness_count"], "pickups")
        self.check_against_scipy(pickups)
        deliveries = self.compare("default", "poor", 12)
        self.assertEqual(deliveries["fitness_count"], "deliveries")
        # The same trials; only what is compared differs, and here it does.
        self.assertEqual(pickups["trials"], deliveries["trials"])
        self.assertNotEqual(pickups["difference"]["mean"], deliveries["difference"]["mean"])
        text = self.compare("default", "poor", 12, "--set", "model.fitness_count=PICKUPS", text=True)
        self.assertIn("pickups per trial (the fitness count)", text)
        self.assertIn("%.2f" % pickups["a"]["pickups"]["mean"], text)

    def test_the_pairs_share_placements_and_seeds_are_strings(self):
        report = self.compare("default", "near", 5)
        self.assertEqual(report["schema"], "forage.compare/2")
        self.assertTrue(report["build_id"])
        self.assertEqual(report["setting"]["robots"], 8)
        seeds = [p["seed"] for p in report["trials"]]
        self.assertTrue(all(isinstance(s, str) and s.isdigit() for s in seeds))
        self.assertEqual(len(set(seeds)), 5)
        # The seeds are forage-sim run's: trial i of the config's seed.
        run = json.loads(subprocess.run(
            [os.path.join(BIN, "forage-sim"), "run", CONFIG, "--genome", self.files["near"],
             "--trials", "5", "--json"], check=True, capture_output=True, text=True).stdout)
        self.assertEqual([t["seed"] for t in run["trials"]], seeds)
        self.assertEqual([t["deliveries"] for t in run["trials"]],
                         [p["deliveries_b"] for p in report["trials"]])


if __name__ == "__main__":
    unittest.main()
