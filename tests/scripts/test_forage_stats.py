#!/usr/bin/python3
"""Unit tests of scripts/forage_stats.py (run with PYTHONPATH=scripts).

Reference values are derived by hand below or quoted from a textbook example;
scipy is used only as a cross-check on top of them.
"""

import math
import unittest

import numpy as np
from scipy import stats

import forage_stats as fs


def t_two_sided_p(t, df):
    """Two-sided p of Student's t for integer df in closed form, independent of
    scipy: Abramowitz & Stegun 26.7.3 / 26.7.4 give A(t|df) = P(|T| < t) as a
    finite series in theta = atan(t / sqrt(df)); p = 1 - A."""
    theta = math.atan(abs(t) / math.sqrt(df))
    s, c2 = math.sin(theta), math.cos(theta) ** 2
    if df % 2 == 0:  # sin(theta) * (1 + 1/2 c^2 + 1*3/(2*4) c^4 + ... up to c^(df-2))
        term, total = 1.0, 1.0
        for k in range(1, df // 2):
            term *= c2 * (2 * k - 1) / (2 * k)
            total += term
        a = s * total
    elif df == 1:
        a = 2 * theta / math.pi
    else:  # 2/pi (theta + sin cos (1 + 2/3 c^2 + 2*4/(3*5) c^4 + ... up to c^(df-3)))
        term, total = 1.0, 1.0
        for k in range(1, (df - 1) // 2):
            term *= c2 * (2 * k) / (2 * k + 1)
            total += term
        a = 2 / math.pi * (theta + s * math.cos(theta) * total)
    return 1.0 - a


# Hand example: a = [1, 2, 3, 4, 5], b = [2, 4, 6].
#   mean_a = 3, sum of squares 4+1+0+1+4 = 10, var_a = 10/4 = 2.5
#   mean_b = 4, sum of squares 4+0+4 = 8,       var_b = 8/2 = 4
# Student: sp^2 = (10 + 8) / (5 + 3 - 2) = 3, se^2 = 3 (1/5 + 1/3) = 8/5,
#   t = -1 / sqrt(1.6) = -0.790569..., df = 6.
# Welch: va/na = 1/2, vb/nb = 4/3, se^2 = 11/6, t = -1 / sqrt(11/6) = -0.738549...,
#   df = (11/6)^2 / ((1/2)^2/4 + (4/3)^2/2) = (121/36) / (137/144) = 484/137 = 3.532847...
HAND_A = [1, 2, 3, 4, 5]
HAND_B = [2, 4, 6]

# Textbook example: Student's (1908) sleep data (Cushny & Peebles), extra hours
# of sleep under two drugs; R's ?sleep / t.test(extra ~ group, data = sleep) prints
# Welch: t = -1.8608, df = 17.776, p-value = 0.07939; with var.equal = TRUE:
# t = -1.8608, df = 18, p-value = 0.07919; means 0.75 and 2.33.
SLEEP_1 = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0]
SLEEP_2 = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4]


class TTests(unittest.TestCase):
    def test_closed_form_reference_agrees_with_known_values(self):
        # df = 2: p = 1 - t / sqrt(2 + t^2); df = 1 (Cauchy): p = 1 - 2 atan(t) / pi.
        self.assertAlmostEqual(t_two_sided_p(1.0, 2), 1 - 1 / math.sqrt(3), places=14)
        self.assertAlmostEqual(t_two_sided_p(1.0, 1), 0.5, places=14)
        # Table value: t(0.975, df = 10) = 2.228 (two-sided 5 %).
        self.assertAlmostEqual(t_two_sided_p(2.228139, 10), 0.05, places=6)

    def test_student_hand_example(self):
        r = fs.student_t_test(HAND_A, HAND_B)
        self.assertEqual((r["mean_a"], r["mean_b"], r["n_a"], r["n_b"]), (3.0, 4.0, 5, 3))
        self.assertAlmostEqual(r["t"], -1 / math.sqrt(1.6), places=12)
        self.assertEqual(r["df"], 6)
        self.assertAlmostEqual(r["p"], t_two_sided_p(r["t"], 6), places=10)
        self.assertAlmostEqual(r["sd_a"], math.sqrt(2.5), places=12)
        self.assertAlmostEqual(r["sd_b"], 2.0, places=12)

    def test_welch_hand_example(self):
        r = fs.welch_t_test(HAND_A, HAND_B)
        self.assertAlmostEqual(r["t"], -1 / math.sqrt(11 / 6), places=12)
        self.assertAlmostEqual(r["df"], 484 / 137, places=12)
        # p falls between the integer-df values around df = 3.53 (fewer df, heavier tails).
        self.assertLess(r["p"], t_two_sided_p(r["t"], 3))
        self.assertGreater(r["p"], t_two_sided_p(r["t"], 4))

    def test_sign_follows_argument_order(self):
        self.assertAlmostEqual(fs.welch_t_test(HAND_B, HAND_A)["t"], 1 / math.sqrt(11 / 6))

    def test_textbook_sleep_data(self):
        w = fs.welch_t_test(SLEEP_1, SLEEP_2)
        self.assertAlmostEqual(w["t"], -1.8608, places=4)
        self.assertAlmostEqual(w["df"], 17.776, places=3)
        self.assertAlmostEqual(w["p"], 0.07939, places=5)
        self.assertAlmostEqual(w["mean_a"], 0.75, places=12)
        self.assertAlmostEqual(w["mean_b"], 2.33, places=12)
        s = fs.student_t_test(SLEEP_1, SLEEP_2)
        self.assertAlmostEqual(s["t"], -1.8608, places=4)
        self.assertEqual(s["df"], 18)
        self.assertAlmostEqual(s["p"], 0.07919, places=5)
        self.assertAlmostEqual(s["p"], t_two_sided_p(s["t"], 18), places=10)

    def test_cross_check_with_scipy(self):
        rng = np.random.default_rng(3)
        for n_a, n_b in [(5, 9), (30, 30), (100, 12)]:
            a, b = rng.normal(10, 2, n_a), rng.normal(11, 5, n_b)
            for equal_var, ours in [(False, fs.welch_t_test), (True, fs.student_t_test)]:
                ref = stats.ttest_ind(a, b, equal_var=equal_var)
                r = ours(a, b)
                self.assertAlmostEqual(r["t"], ref.statistic, places=10)
                self.assertAlmostEqual(r["p"], ref.pvalue, places=10)

    def test_too_few_values_give_nan(self):
        for test in (fs.welch_t_test, fs.student_t_test):
            for a, b in [([1.0], [1.0, 2.0]), ([], [1.0, 2.0, 3.0]), ([1.0, 2.0], [5.0])]:
                r = test(a, b)
                self.assertTrue(math.isnan(r["t"]) and math.isnan(r["p"]), (test, a, b))
                self.assertTrue(math.isnan(r["df"]))

    def test_zero_variance_in_both(self):
        for test in (fs.welch_t_test, fs.student_t_test):
            same = test([2, 2, 2], [2, 2])
            self.assertEqual((same["t"], same["p"]), (0.0, 1.0))
            differ = test([2, 2, 2], [3, 3])
            self.assertEqual((differ["t"], differ["p"]), (-math.inf, 0.0))
        self.assertTrue(math.isnan(fs.welch_t_test([2, 2, 2], [3, 3])["df"]))
        self.assertEqual(fs.student_t_test([2, 2, 2], [3, 3])["df"], 3)

    def test_zero_variance_in_one(self):
        # a constant: se^2 = var_b / n_b = 1/3, t = (1 - 2) / sqrt(1/3); Welch df = n_b - 1 = 2.
        r = fs.welch_t_test([1, 1, 1], [1, 2, 3])
        self.assertAlmostEqual(r["t"], -math.sqrt(3), places=12)
        self.assertAlmostEqual(r["df"], 2.0, places=12)
        self.assertAlmostEqual(r["p"], t_two_sided_p(-math.sqrt(3), 2), places=10)


class LogLinearRegression(unittest.TestCase):
    def test_exact_line_base2(self):
        # y = 3 + 2 log2(x): log2 x = 0..4, y = 3, 5, 7, 9, 11.
        r = fs.loglinear_regression([1, 2, 4, 8, 16], [3, 5, 7, 9, 11])
        self.assertAlmostEqual(r["slope"], 2.0, places=12)
        self.assertAlmostEqual(r["intercept"], 3.0, places=12)
        self.assertAlmostEqual(r["r2"], 1.0, places=12)
        self.assertLess(r["p"], 1e-12)
        self.assertEqual(r["n"], 5)

    def test_exact_line_other_base(self):
        # y = 1 - 0.5 log10(x).
        r = fs.loglinear_regression([1, 10, 100, 1000], [1, 0.5, 0, -0.5], base=10)
        self.assertAlmostEqual(r["slope"], -0.5, places=12)
        self.assertAlmostEqual(r["intercept"], 1.0, places=12)
        self.assertLess(r["p"], 1e-10)

    def test_noisy_hand_example(self):
        # x = 1, 2, 4, 8 -> u = log2 x = 0, 1, 2, 3 (mean 1.5); y = 1, 3, 2, 5 (mean 2.75).
        #   Suu = 2.25 + 0.25 + 0.25 + 2.25 = 5
        #   Suy = (-1.5)(-1.75) + (-0.5)(0.25) + (0.5)(-0.75) + (1.5)(2.25) = 5.5
        #   Syy = 3.0625 + 0.0625 + 0.5625 + 5.0625 = 8.75
        #   slope = 5.5 / 5 = 1.1, intercept = 2.75 - 1.1 * 1.5 = 1.1
        #   r2 = Suy^2 / (Suu Syy) = 30.25 / 43.75 = 121/175
        #   SSE = Syy - slope Suy = 8.75 - 6.05 = 2.7, se = sqrt(2.7 / 2 / 5) = sqrt(0.27)
        #   t = 1.1 / sqrt(0.27), df = 2: p = 1 - t / sqrt(2 + t^2)
        r = fs.loglinear_regression([1, 2, 4, 8], [1, 3, 2, 5])
        self.assertAlmostEqual(r["slope"], 1.1, places=12)
        self.assertAlmostEqual(r["intercept"], 1.1, places=12)
        self.assertAlmostEqual(r["r2"], 121 / 175, places=12)
        self.assertAlmostEqual(r["se"], math.sqrt(0.27), places=12)
        t = 1.1 / math.sqrt(0.27)
        self.assertAlmostEqual(r["t"], t, places=12)
        self.assertAlmostEqual(r["p"], 1 - t / math.sqrt(2 + t * t), places=12)
        self.assertAlmostEqual(r["p"], 0.168478, places=6)

    def test_cross_check_with_scipy(self):
        rng = np.random.default_rng(5)
        x = np.array([4, 8, 16, 32, 64, 4, 8, 16, 32, 64], dtype=float)
        y = 0.3 * np.log2(x) + rng.normal(0, 0.2, x.size)
        ref = stats.linregress(np.log2(x), y)
        r = fs.loglinear_regression(x, y)
        for key, value in [("slope", ref.slope), ("intercept", ref.intercept),
                           ("r2", ref.rvalue ** 2), ("p", ref.pvalue), ("se", ref.stderr)]:
            self.assertAlmostEqual(r[key], value, places=10, msg=key)

    def test_degenerate(self):
        two = fs.loglinear_regression([1, 2], [5, 7])
        self.assertAlmostEqual(two["slope"], 2.0)
        self.assertTrue(math.isnan(two["p"]))
        self.assertEqual(two["n"], 2)
        self.assertTrue(math.isnan(fs.loglinear_regression([3, 3, 3], [1, 2, 3])["slope"]))
        flat = fs.loglinear_regression([1, 2, 4], [5, 5, 5])
        self.assertEqual(flat["slope"], 0.0)
        self.assertTrue(math.isnan(flat["p"]) and math.isnan(flat["r2"]))
        with self.assertRaises(ValueError):
            fs.loglinear_regression([0, 1, 2], [1, 2, 3])
        with self.assertRaises(ValueError):
            fs.loglinear_regression([1, 2, 3], [1, 2])
        with self.assertRaises(ValueError):
            fs.loglinear_regression([1, 2, 3], [1, 2, 3], base=1)


class PercentImprovement(unittest.TestCase):
    def test_values(self):
        self.assertAlmostEqual(fs.percent_improvement(1.66, 1.0), 66.0)
        self.assertAlmostEqual(fs.percent_improvement(3.0, 2.0), 50.0)
        self.assertAlmostEqual(fs.percent_improvement(50, 100), -50.0)
        self.assertEqual(fs.percent_improvement(2.0, 2.0), 0.0)
        self.assertTrue(math.isnan(fs.percent_improvement(1.0, 0)))


if __name__ == "__main__":
    unittest.main()
