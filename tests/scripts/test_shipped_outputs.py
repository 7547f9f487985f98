#!/usr/bin/python3
"""The example outputs shipped in docs/paper-quick were made by a model that computes what
this build computes: their model fingerprint (scripts/model_fingerprint.py) is this
forage-sim's. A change of the model makes this fail until the outputs are made again
(`scripts/reproduce-paper --budget quick --out docs/paper-quick`, then docs/paper-quick's
README updated), so they cannot go stale without a word.

Needs FORAGE_BIN (the directory of forage-sim) and FORAGE_SOURCE.
"""
import os
import sys
import unittest

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
sys.path.insert(0, os.path.join(SOURCE, "scripts"))
import model_fingerprint  # noqa: E402


class ShippedOutputs(unittest.TestCase):
    def test_paper_quick_was_made_by_this_model(self):
        path = os.path.join(SOURCE, "docs", "paper-quick", model_fingerprint.FILE_NAME)
        with open(path) as f:
            shipped = f.read().strip()
        current = model_fingerprint.fingerprint(os.path.join(BIN, "forage-sim"))
        self.assertEqual(shipped, current,
                         "docs/paper-quick was made by a model whose results differ from this "
                         "build's: make it again with scripts/reproduce-paper --budget quick")


if __name__ == "__main__":
    unittest.main()
