#!/usr/bin/python3
"""The run report in a real browser (Debian's headless Chromium): evolve keeps
RUN_DIR/report.html current after every generation, and while the run goes on
the page says so and reloads itself; a master killed with SIGKILL leaves a
readable report, and the resumed run finishes it with the validation, the
exported genome and its replay. The page shows as many generations as
history.csv, loads with no error, and `forage-master report` writes the same
from a read-only copy of the run directory as another user.

Needs FORAGE_BIN (the directory of forage-master, forage-worker and
forage-sim) and FORAGE_SOURCE; skipped, saying so, where no chromium is
installed.
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest

import headless_chromium

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
CONFIG = os.path.join(SOURCE, "tests/data/tiny_evolution.textproto")


def master(*args, **kwargs):
    return subprocess.run([os.path.join(BIN, "forage-master"), *args], capture_output=True,
                          text=True, **kwargs)


@unittest.skipUnless(headless_chromium.find_chromium(),
                     "no chromium on PATH: the browser tests need Debian's chromium "
                     "(scripts/install-deps installs it)")
class ReportInBrowser(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="forage-report-")
        os.chmod(cls.tmp, 0o755)  # for the reader that is not root
        cls.browser = headless_chromium.Browser(height=1600).__enter__()

    @classmethod
    def tearDownClass(cls):
        cls.browser.__exit__(None, None, None)
        for root, dirs, files in os.walk(cls.tmp):
            os.chmod(root, 0o755)
        shutil.rmtree(cls.tmp)

    def open_report(self, path):
        page = self.browser.open("file://" + path)
        self.assertEqual(page.errors, [], path)
        return page

    def history_rows(self, run):
        with open(os.path.join(run, "history.csv")) as f:
            return len(list(csv.DictReader(f)))

    def test_a_killed_run_keeps_its_report_and_the_resumed_run_finishes_it(self):
        run = os.path.join(self.tmp, "killed")
        # Long enough to be killed between generations: many short generations.
        evolve = subprocess.Popen(
            [os.path.join(BIN, "forage-master"), "evolve", CONFIG, "--run-dir", run,
             "--local-workers", "2", "--quiet", "--set", "ga.generations=400", "--set",
             "ga.diversity_threshold=0", "--set", "ga.population=8", "--set", "ga.trials=1",
             "--set", "length_seconds=30"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        report = os.path.join(run, "report.html")
        deadline = time.monotonic() + 60
        generations = 0
        while time.monotonic() < deadline and evolve.poll() is None:
            if os.path.exists(report):
                page = self.open_report(report)
                generations = page.evaluate("report.generations.generation.length")
                if generations >= 3:
                    break
            time.sleep(0.2)
        os.killpg(evolve.pid, signal.SIGKILL)
        evolve.wait()
        self.assertGreaterEqual(generations, 3, "report.html did not follow the run")
        with open(report, encoding="utf-8") as f:
            text = f.read()
        self.assertIn('http-equiv="refresh"', text)  # an unfinished run's page reloads
        page = self.open_report(report)
        self.assertIn("In progress", page.evaluate("document.getElementById('status').textContent"))
        self.assertFalse(page.evaluate("report.finished"))

        resumed = master("resume", run, "--local-workers", "2", "--quiet", check=False,
                         timeout=600)
        self.assertEqual(resumed.returncode, 0, resumed.stderr)
        with open(report, encoding="utf-8") as f:
            self.assertNotIn('http-equiv="refresh"', f.read())
        page = self.open_report(report)
        self.assertTrue(page.evaluate("report.finished"))
        self.assertEqual(page.evaluate("report.generations.generation.length"),
                         self.history_rows(run))
        self.assertEqual(page.evaluate("document.getElementById('generation-count').textContent"),
                         str(self.history_rows(run)))

    def test_a_cma_es_report_shows_its_step_size_and_mean(self):
        run = os.path.join(self.tmp, "cma-es")
        done = master("evolve", os.path.join(SOURCE, "tests/data/tiny_cma_es.textproto"),
                      "--run-dir", run, "--local-workers", "2", "--quiet", check=False,
                      timeout=600)
        self.assertEqual(done.returncode, 0, done.stderr)
        page = self.open_report(os.path.join(run, "report.html"))
        self.assertEqual(page.evaluate("report.optimiser"), "CMA-ES")
        with open(os.path.join(run, "history.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(page.evaluate("report.generations.sigma"),
                         [float(r["sigma"]) for r in rows])
        self.assertEqual(page.evaluate("report.generations.mean_genes[0]"),
                         [float(r["mean_pss"]) for r in rows])
        facts = page.evaluate("document.getElementById('facts').textContent")
        self.assertIn("evaluation budget", facts)
        self.assertIn("CMA-ES", facts)
        self.assertIn("step size", page.evaluate(
            "document.getElementById('diversity-note').textContent"))
        self.assertEqual(page.errors, [])

    def test_finished_report_matches_history_and_exports(self):
        run = os.path.join(self.tmp, "finished")
        done = master("evolve", CONFIG, "--run-dir", run, "--local-workers", "2", "--quiet",
                      check=False, timeout=600)
        self.assertEqual(done.returncode, 0, done.stderr)
        page = self.open_report(os.path.join(run, "report.html"))
        self.assertEqual(page.evaluate("report.generations.generation.length"),
                         self.history_rows(run))
        # The validation table marks the exported candidate, which is best.json's genome.
        exported = page.evaluate("document.querySelector('tr.exported').cells[8].textContent")
        self.assertEqual(exported, "exported: highest validated mean")
        with open(os.path.join(run, "best.json")) as f:
            best = json.load(f)
        genome = page.evaluate("report.exported.genome")
        self.assertEqual(genome, [best["genome"][g] for g in
                                  ("pss", "prn", "usv", "risd", "rsf", "rlp", "rpd")])
        # The replay of the exported genome is embedded and draws.
        self.assertTrue(page.evaluate("!!document.getElementById('replay-frame')"))
        frame_robots = page.evaluate(
            "document.getElementById('replay-frame').contentWindow.replay.robots")
        self.assertEqual(frame_robots, 8)
        self.assertEqual(page.errors, [])

        # From a read-only copy, as another user.
        if os.geteuid() == 0:
            copy = os.path.join(self.tmp, "read-only")
            shutil.copytree(run, copy)
            for root, dirs, files in os.walk(copy):
                for f in files:
                    os.chmod(os.path.join(root, f), 0o444)
                os.chmod(root, 0o555)
            out_dir = os.path.join(self.tmp, "out")
            os.mkdir(out_dir)
            os.chmod(out_dir, 0o777)
            out = os.path.join(out_dir, "report.html")
            copied = subprocess.run(["runuser", "-u", "nobody", "--",
                                     os.path.join(BIN, "forage-master"), "report", copy, "--out",
                                     out], capture_output=True, text=True)
            self.assertEqual(copied.returncode, 0, copied.stderr)
            page = self.open_report(out)
            self.assertEqual(page.evaluate("report.generations.generation.length"),
                             self.history_rows(run))

    def test_bad_input_is_a_clear_error(self):
        missing = master("report", os.path.join(self.tmp, "no-such-run"))
        self.assertEqual(missing.returncode, 2)
        self.assertIn("no-such-run", missing.stderr)
        self.assertEqual(missing.stdout, "")


if __name__ == "__main__":
    unittest.main()
