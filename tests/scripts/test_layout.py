#!/usr/bin/python3
"""The layout CONTRIBUTING.md describes is the tree's: every folder its tables name exists,
and every wing of master/src is in its table; and the code keeps the size bars
(scripts/check-code-sizes: no file over 700 lines, no function over 100)."""

import os
import re
import subprocess
import unittest

SOURCE = os.environ.get("FORAGE_SOURCE", os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))))


class LayoutMatchesContributing(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(os.path.join(SOURCE, "CONTRIBUTING.md"), encoding="utf-8") as f:
            cls.text = f.read()
        # Table rows whose first cell is a folder: | `master/src/run/` | ...
        cls.folders = re.findall(r"^\s*\|\s*`([\w./-]+/)`\s*\|", cls.text, re.M)

    def test_every_folder_named_exists(self):
        self.assertGreater(len(self.folders), 3, "CONTRIBUTING.md has no layout table")
        for folder in self.folders:
            self.assertTrue(os.path.isdir(os.path.join(SOURCE, folder)),
                            f"CONTRIBUTING.md names {folder}, which does not exist")

    def test_every_master_wing_is_named(self):
        src = os.path.join(SOURCE, "master", "src")
        wings = sorted(d for d in os.listdir(src) if os.path.isdir(os.path.join(src, d)))
        for wing in wings:
            self.assertIn(f"master/src/{wing}/", self.folders,
                          f"master/src/{wing}/ is not in CONTRIBUTING.md's table of wings")
        # The wings hold every source: nothing is left loose in master/src.
        loose = [f for f in os.listdir(src) if os.path.isfile(os.path.join(src, f))]
        self.assertEqual(loose, [], "files outside a wing of master/src")

    def test_code_sizes(self):
        done = subprocess.run([os.path.join(SOURCE, "scripts", "check-code-sizes"), SOURCE],
                              capture_output=True, text=True, check=False)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)


if __name__ == "__main__":
    unittest.main()
