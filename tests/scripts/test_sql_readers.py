#!/usr/bin/python3
"""A run store read the way analysts read it: pandas.read_sql on run.db with the
sqlite3 module alone (no protobuf), against forage-master's own exports.

Needs FORAGE_BIN (the directory of forage-master) and FORAGE_SOURCE.
"""

import csv
import io
import json
import os
import shutil
import sqlite3
import subprocess
import tempfile
import unittest

import pandas as pd

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
GENES = ["pss", "prn", "usv", "risd", "rsf", "rlp", "rpd"]


class SqlReaders(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="forage-sql-")
        cls.run_dir = os.path.join(cls.tmp.name, "run")
        subprocess.run([os.path.join(BIN, "forage-master"), "evolve",
                        os.path.join(SOURCE, "tests/data/tiny_evolution.textproto"),
                        "--run-dir", cls.run_dir, "--local-workers", "1", "--quiet"],
                       check=True, stdout=subprocess.DEVNULL)
        cls.db = sqlite3.connect(f"file:{cls.run_dir}/run.db?mode=ro", uri=True)

    @classmethod
    def tearDownClass(cls):
        cls.db.close()
        cls.tmp.cleanup()

    def export(self, fmt):
        return subprocess.run([os.path.join(BIN, "forage-master"), "export", self.run_dir,
                               "--format", fmt], check=True, capture_output=True,
                              text=True).stdout

    def test_genes_and_fitness_are_typed_columns(self):
        df = pd.read_sql("SELECT generation, individual, " + ", ".join(GENES) +
                         ", fitness, worker FROM evaluations ORDER BY generation, individual",
                         self.db)
        self.assertEqual(len(df), 8 * 4)
        for column in GENES + ["fitness"]:
            self.assertEqual(str(df[column].dtype), "float64", column)
        # The same numbers as the evaluations export, bit for bit.
        # round_trip: pandas' default float parser may be off by an ulp.
        exported = pd.read_csv(io.StringIO(self.export("evaluations")), float_precision="round_trip")
        self.assertEqual(list(exported.columns[:9]), ["generation", "individual"] + GENES)
        for column in GENES + ["fitness"]:
            self.assertTrue((exported[column].to_numpy() == df[column].to_numpy()).all(), column)

    def test_run_info_and_generation_summary_views(self):
        info = pd.read_sql("SELECT * FROM run_info", self.db)
        self.assertEqual(len(info), 1)
        best = json.loads(self.export("json"))
        self.assertEqual(info.loc[0, "run_id"], best["provenance"]["run_id"])
        self.assertEqual(int(info.loc[0, "seed"]), int(best["provenance"]["seed"]))
        self.assertIn("population", info.loc[0, "config_text"])
        summary = pd.read_sql("SELECT * FROM generation_summary ORDER BY generation", self.db)
        history = list(csv.DictReader(io.StringIO(self.export("csv"))))
        self.assertEqual(len(summary), len(history))
        for row, h in zip(summary.itertuples(), history):
            self.assertEqual(row.best, float(h["best"]))
            for gene in GENES:
                self.assertEqual(getattr(row, gene), float(h[gene]), gene)

    def test_the_python_reader(self):
        import sys
        sys.path.insert(0, os.path.join(SOURCE, "scripts"))
        import forage_run
        os.environ["FORAGE_MASTER"] = os.path.join(BIN, "forage-master")
        info = forage_run.info(self.run_dir)
        self.assertEqual(info["seed"], 7)
        self.assertEqual(len(forage_run.generations(self.run_dir)), 4)
        evaluations = forage_run.evaluations(self.run_dir)
        self.assertEqual(len(evaluations), 8 * 4)
        trials = forage_run.trials(self.run_dir)
        self.assertEqual(len(trials), 8 * 4 * 2)  # two trials per evaluation
        self.assertEqual(str(trials["seed"].dtype), "uint64")
        # The fitness is the mean of its trials' deliveries.
        mean = trials.groupby(["generation", "individual"])["deliveries"].mean().to_numpy()
        self.assertTrue((mean == evaluations["fitness"].to_numpy()).all())
        self.assertEqual(len(forage_run.validations(self.run_dir)), 3)
        progress = forage_run.progress(self.run_dir)
        self.assertEqual(list(progress["generation"]), [0, 1, 2, 3])
        self.assertEqual(forage_run.best(self.run_dir)["provenance"]["seed"], 7)


    def test_validation_rows_deleted_after_the_run_are_damage(self):
        """A finished run whose validation rows were deleted fails verify, and export refuses it."""
        copy = os.path.join(tempfile.mkdtemp(prefix="forage-deleted-"), "run")
        try:
            shutil.copytree(self.run_dir, copy)
            db = sqlite3.connect(os.path.join(copy, "run.db"))
            db.execute("DELETE FROM validations")
            db.commit()
            db.close()
            master = os.path.join(BIN, "forage-master")
            verify = subprocess.run([master, "verify", copy], capture_output=True, text=True)
            self.assertEqual(verify.returncode, 1, verify.stdout + verify.stderr)
            self.assertIn("records the validation of 3 candidates, but the store holds 0",
                          verify.stdout + verify.stderr)
            export = subprocess.run([master, "export", copy, "--format", "json"],
                                    capture_output=True, text=True)
            self.assertNotEqual(export.returncode, 0)
            self.assertEqual(export.stdout, "")
        finally:
            shutil.rmtree(os.path.dirname(copy))

    def test_a_read_only_copy_reads_as_another_user(self):
        """forage_run and the README's pandas line on a 0555 copy, as user nobody."""
        if os.geteuid() != 0:
            self.skipTest("needs root to run as nobody")
        base = tempfile.mkdtemp(prefix="forage-ro-")
        try:
            os.chmod(base, 0o755)
            copy = os.path.join(base, "run")
            shutil.copytree(self.run_dir, copy)
            for root, dirs, files in os.walk(copy):
                for f in files:
                    os.chmod(os.path.join(root, f), 0o444)
                os.chmod(root, 0o555)
            script = (
                "import sys, sqlite3, pandas\n"
                f"sys.path.insert(0, {os.path.join(SOURCE, 'scripts')!r})\n"
                "import forage_run\n"
                f"print(len(forage_run.generations({copy!r})), len(forage_run.evaluations({copy!r})))\n"
                f"db = sqlite3.connect('file:{copy}/run.db?immutable=1', uri=True)\n"
                "print(len(pandas.read_sql('SELECT generation, pss, fitness FROM evaluations', db)))\n")
            out = subprocess.run(["runuser", "-u", "nobody", "--", "/usr/bin/python3", "-c", script],
                                 capture_output=True, text=True)
            self.assertEqual(out.returncode, 0, out.stderr)
            self.assertEqual(out.stdout.split(), ["4", "32", "32"])
            self.assertFalse(os.path.exists(os.path.join(copy, "run.db-shm")))
        finally:
            for root, dirs, files in os.walk(base):
                os.chmod(root, 0o755)
            shutil.rmtree(base)


if __name__ == "__main__":
    unittest.main()
