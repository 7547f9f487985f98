"""The verdicts of reproduce-paper's claims table, on made-up results: a claim about a
setting that was not run is "not tested", and a trend holds only when both slopes point the
paper's way with p < 0.05 ("not significant" when they point that way without it).

Run by CTest as: /usr/bin/python3 -m unittest test_paper_claims, with PYTHONPATH=scripts.
"""
import importlib.machinery
import importlib.util
import os
import types
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "reproduce-paper")


def load_script():
    loader = importlib.machinery.SourceFileLoader("reproduce_paper", SCRIPT)
    spec = importlib.util.spec_from_loader("reproduce_paper", loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return module


rp = load_script()


def rows_of(settings, rate):
    """Results where rate(setting, algorithm) is the foraging rate; MPFA's times lower."""
    rows = {}
    for s in settings:
        for a in rp.ALGORITHMS:
            r = {"rate_mean": rate(s, a)}
            for short in ["collision", "travel", "search"]:
                r[f"{short}_mean"] = 1.0 if a == "mpfa" else 2.0
            rows[(s, a)] = [r]
    return rows


def verdicts(settings, rate):
    study = types.SimpleNamespace(settings=settings)
    return {claim: verdict for claim, verdict, _ in rp.claims(study, rows_of(settings, rate))}


def scalability(*labels):
    return [s for s in rp.SETTINGS if s[0] == "scalability" and s[1] in labels]


def claim_about(table, words):
    return next(v for c, v in table.items() if words in c)


class PaperClaimsTest(unittest.TestCase):
    def test_a_gain_at_a_setting_not_run_is_not_tested(self):
        table = verdicts(scalability("r4", "r8"), lambda s, a: s[2] * (2 if a == "mpfa" else 1))
        self.assertEqual(claim_about(table, "largest scalability gain"), "not tested")
        table = verdicts(scalability("r4", "r64"),
                         lambda s, a: 10 * (3 if a == "mpfa" and s[1] == "r64" else 1.5 if a == "mpfa" else 1))
        self.assertEqual(claim_about(table, "largest scalability gain"), "holds")

    def test_a_falling_trend_holds_only_when_both_slopes_are_significant(self):
        settings = scalability("r4", "r8", "r16", "r32", "r64")
        clean = {"r4": 10, "r8": 9, "r16": 8, "r32": 7, "r64": 6}
        noisy = {"r4": 10, "r8": 6, "r16": 11, "r32": 5, "r64": 9.5}  # falls a little, p >> 0.05
        table = verdicts(settings, lambda s, a: clean[s[1]] * (1.1 if a == "mpfa" else 1))
        self.assertEqual(claim_about(table, "falls as the swarm size grows"), "holds")
        table = verdicts(settings, lambda s, a: (noisy if a == "mpfa" else clean)[s[1]])
        self.assertEqual(claim_about(table, "falls as the swarm size grows"), "not significant")
        table = verdicts(settings, lambda s, a: 20 - clean[s[1]])
        self.assertEqual(claim_about(table, "falls as the swarm size grows"), "does not hold")


if __name__ == "__main__":
    unittest.main()
