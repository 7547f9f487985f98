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

    def test_every_wing_is_named(self):
        for component in ("master", "worker"):
            src = os.path.join(SOURCE, component, "src")
            wings = sorted(d for d in os.listdir(src) if os.path.isdir(os.path.join(src, d)))
            for wing in wings:
                self.assertIn(f"{component}/src/{wing}/", self.folders,
                              f"{component}/src/{wing}/ is not in CONTRIBUTING.md's tables")
            # The wings hold every source: nothing is left loose in src/.
            loose = [f for f in os.listdir(src) if os.path.isfile(os.path.join(src, f))]
            self.assertEqual(loose, [], f"files outside a wing of {component}/src")

    def test_includes_go_one_way(self):
        """Each component includes only itself and the layers below it; the master sees
        the simulator's configs, gene table and random numbers, never the simulator; and
        the master's wings include one another in the order CONTRIBUTING.md gives."""
        allowed = {
            "common": {"common"},
            "sim_core": {"sim_core", "common"},
            "proto": {"proto", "sim_core", "common"},
            "worker": {"worker", "proto", "sim_core", "common"},
            "master": {"master", "proto", "sim_core", "common"},
            "python": {"python", "worker", "proto", "sim_core", "common"},
        }
        master_sees = {"forage/sim_core/config.h", "forage/sim_core/genes.h",
                       "forage/sim_core/rng.h"}
        wings_allowed = {
            "optimiser": {"optimiser"}, "dispatch": {"dispatch"}, "store": {"store"},
            "run": {"run", "optimiser", "dispatch", "store"},
            "output": {"output", "run", "optimiser", "dispatch", "store"},
            "cli": {"cli", "output", "run", "optimiser", "dispatch", "store"},
        }
        include = re.compile(r'^#include "(forage/(\w+)/[^"]+)"', re.M)
        problems = []
        for component, may in allowed.items():
            for base, _, files in os.walk(os.path.join(SOURCE, component)):
                for name in files:
                    if not name.endswith((".cpp", ".h")):
                        continue
                    path = os.path.join(base, name)
                    rel = os.path.relpath(path, SOURCE)
                    with open(path, encoding="utf-8") as f:
                        text = f.read()
                    wing = re.match(r"master/(?:src|include/forage/master)/(\w+)/", rel)
                    for header, layer in include.findall(text):
                        if layer not in may:
                            problems.append(f"{rel} includes {header}: {component} may not")
                        elif component == "master" and layer == "sim_core" and \
                                header not in master_sees:
                            problems.append(f"{rel} includes {header}: the master does not "
                                            "see the simulator")
                        m = re.match(r"forage/master/(\w+)/", header)
                        if wing and m and wing.group(1) in wings_allowed and \
                                m.group(1) not in wings_allowed[wing.group(1)] and \
                                header != "forage/master/dispatch/local_workers.h":
                            problems.append(f"{rel} includes {header}: wing {wing.group(1)} "
                                            f"may not use wing {m.group(1)}")
        self.assertEqual(problems, [])

    def test_code_sizes(self):
        done = subprocess.run([os.path.join(SOURCE, "scripts", "check-code-sizes"), SOURCE],
                              capture_output=True, text=True, check=False)
        self.assertEqual(done.returncode, 0, done.stdout + done.stderr)


if __name__ == "__main__":
    unittest.main()
