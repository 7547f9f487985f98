#!/usr/bin/python3
"""docs/outputs.md against the outputs themselves: a short evolution is run, every JSON,
JSON Lines and CSV output and every run.db table and view is read, and its keys (nested
keys dotted, list elements as `[]`) or columns must be exactly those the document's tables
list for it.

Conventions of the tables' first column: `a.*` covers every key under `a`;
`x.pss` … `x.rpd` stands for the seven genes; `summary.FIGURE.k` for each figure; a cell may
list several keys. A key whose meaning says "absent" or "while it goes on" may be missing
from a given output (it exists only in some states); every other listed key must appear.

Needs FORAGE_BIN (the directory of forage-master, forage-sim and forage-worker) and
FORAGE_SOURCE.
"""

import csv
import io
import json
import os
import re
import sqlite3
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET
import zipfile

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
DOC = os.path.join(SOURCE, "docs/outputs.md")
CONFIG = os.path.join(SOURCE, "tests/data/tiny_evolution.textproto")
GENES = ["pss", "prn", "usv", "risd", "rsf", "rlp", "rpd"]
FIGURES = ["deliveries", "pickups", "foraging_rate", "collision_per_robot_per_target_s",
           "travel_per_robot_per_target_s", "search_per_robot_per_target_s", "collision_s",
           "travel_s", "search_s"]
OPTIONAL = re.compile(r"absent|while it goes on")


def expand(cell):
    """The keys a first-column cell stands for."""
    keys = re.findall(r"`([^`]+)`", cell)
    if "…" in cell and len(keys) == 2 and keys[0].endswith("pss"):
        prefix = keys[0][:-len("pss")]
        return [prefix + g for g in GENES]
    out = []
    for k in keys:
        if "FIGURE" in k:
            out += [k.replace("FIGURE", f) for f in FIGURES]
        else:
            out.append(k)
    return out


def sections():
    """{heading: [(name or None, {key: optional})]} of docs/outputs.md's tables."""
    result, heading, name = {}, None, None
    for line in open(DOC, encoding="utf-8"):
        if line.startswith("## "):
            heading, name = line[3:].strip(), None
            result[heading] = []
            continue
        m = re.match(r"^(Table|View) `(\w+)`", line)
        if m:
            name = m.group(2)
            continue
        if heading and line.startswith("| `"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            meaning = " ".join(cells[1:])
            if not result[heading] or result[heading][-1][0] != name:
                result[heading].append((name, {}))
            for key in expand(cells[0]):
                result[heading][-1][1][key] = bool(OPTIONAL.search(meaning))
    return result


def flatten(value, prefix=""):
    keys = set()
    if isinstance(value, dict):
        for k, v in value.items():
            path = f"{prefix}.{k}" if prefix else k
            keys.add(path)
            keys |= flatten(v, path)
    elif isinstance(value, list):
        keys.add(prefix + "[]")
        for v in value:
            keys |= flatten(v, prefix + "[]")
    return keys


def leaves(keys):
    """Drop the keys of containers (whose own keys are listed)."""
    return {k for k in keys if k + "[]" not in keys and
            not any(o.startswith(k + ".") or o.startswith(k + "[].") for o in keys)}


class OutputsMatchTheirDocument(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.doc = sections()
        cls.tmp = tempfile.TemporaryDirectory(prefix="forage-outputs-")
        cls.run_dir = os.path.join(cls.tmp.name, "run")
        cls.master = os.path.join(BIN, "forage-master")
        cls.sim = os.path.join(BIN, "forage-sim")
        subprocess.run([cls.master, "evolve", CONFIG, "--run-dir", cls.run_dir, "--local-workers",
                        "1", "--quiet"], check=True, stdout=subprocess.DEVNULL)
        # The same run bred by CMA-ES, whose history and status have columns of their own.
        cls.cma_dir = os.path.join(cls.tmp.name, "cma")
        subprocess.run([cls.master, "evolve", CONFIG, "--run-dir", cls.cma_dir, "--local-workers",
                        "1", "--quiet", "--set", "optimiser.kind=CMA_ES"], check=True,
                       stdout=subprocess.DEVNULL)
        genome = os.path.join(cls.tmp.name, "genome.textproto")
        with open(genome, "w") as f:
            f.write("pss: 0.3 prn: 0.01 usv: 0.3 risd: 0.5 rsf: 2 rlp: 5 rpd: 0.2\n")
        cls.genome = genome

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def output(self, *argv):
        return subprocess.run(list(argv), check=True, capture_output=True, text=True).stdout

    def check_keys(self, heading, documents):
        (name, documented), = self.doc[heading]
        actual = set()
        for d in documents:
            actual |= leaves(flatten(d))
        wildcards = [k[:-2] for k in documented if k.endswith(".*")]
        listed = {k for k in documented if not k.endswith(".*")}
        # b.* is "the same as a.*": a wildcard that covers B's keys.
        covered = {k for k in actual if any(k.startswith(w + ".") for w in wildcards)}
        self.assertEqual(sorted(actual - listed - covered), [], f"{heading}: undocumented keys")
        missing = sorted(k for k in listed - actual if not documented[k])
        self.assertEqual(missing, [], f"{heading}: documented keys that no output has")

    def check_columns(self, heading, header, name=None, then=None):
        tables = dict(self.doc[heading])
        expected = list(tables[name].keys()) + (list(tables[then].keys()) if then else [])
        self.assertEqual(header, expected, heading)

    def test_best_json(self):
        with open(os.path.join(self.run_dir, "best.json")) as f:
            self.check_keys("best.json", [json.load(f)])

    def test_history_csv(self):
        with open(os.path.join(self.run_dir, "history.csv")) as f:
            self.check_columns("history.csv", next(csv.reader(f)))
        with open(os.path.join(self.cma_dir, "history.csv")) as f:
            self.check_columns("history.csv", next(csv.reader(f)), then="cma_es")

    def test_evaluations_and_trials_csv(self):
        for fmt, heading in (("evaluations", "evaluations.csv"), ("trials", "trials.csv")):
            text = self.output(self.master, "export", self.run_dir, "--format", fmt)
            self.check_columns(heading, next(csv.reader(io.StringIO(text))))

    def test_progress_jsonl(self):
        with open(os.path.join(self.run_dir, "progress.jsonl")) as f:
            self.check_keys("progress.jsonl", [json.loads(line) for line in f])

    def test_status_json(self):
        status = [json.loads(self.output(self.master, "status", d, "--json"))
                  for d in (self.run_dir, self.cma_dir)]
        self.check_keys("forage-master status --json", status)

    def test_sim_run_json(self):
        report = json.loads(self.output(self.sim, "run", CONFIG, "--trials", "3", "--json"))
        self.check_keys("forage-sim run --json", [report])

    def test_trajectory_npz(self):
        path = os.path.join(self.tmp.name, "trial.npz")
        self.output(self.sim, "run", CONFIG, "--trials", "1", "--trajectory", path)
        # Read as a zip (numpy may not be importable by this python3): one NAME.npy per key.
        with zipfile.ZipFile(path) as npz:
            arrays = {name[:-len(".npy")]: None for name in npz.namelist()}
        self.check_keys("forage-sim run --trajectory (.npz)", [arrays])

    def test_compare_json(self):
        report = json.loads(self.output(self.sim, "compare", CONFIG, "--genome",
                                        os.path.join(self.run_dir, "best.json"), "--genome",
                                        self.genome, "--trials", "4", "--json"))
        self.check_keys("forage-sim compare --json", [report])

    def test_argos_attributes(self):
        loop = ET.parse(os.path.join(self.run_dir, "best.argos.xml")).getroot()
        actual = set(loop.find("CPFA").attrib) | set(loop.find("settings").attrib)
        documented = set()
        for _, keys in self.doc["ARGoS exports"]:
            documented |= set(keys)
        nests = {k for k in actual if re.fullmatch(r"NestPosition_\d+", k)}
        self.assertEqual(len(nests), 4)
        self.assertEqual(sorted(actual - nests), sorted(documented - {"NestPosition_0"}))

    def test_run_db_tables_and_views(self):
        db = sqlite3.connect(f"file:{self.run_dir}/run.db?mode=ro", uri=True)
        try:
            documented = dict(self.doc["run.db"])
            self.assertEqual(sorted(documented),
                             sorted(r[0] for r in db.execute(
                                 "SELECT name FROM sqlite_master WHERE type IN ('table', 'view')")))
            for name, keys in documented.items():
                columns = [r[1] for r in db.execute(f"PRAGMA table_info({name})")]
                self.assertEqual(columns, list(keys), name)
            stored = sorted(r[0] for r in db.execute("SELECT key FROM run"))
            self.assertEqual(stored, sorted(documented["run_info"]))
        finally:
            db.close()


if __name__ == "__main__":
    unittest.main()
