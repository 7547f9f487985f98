#!/usr/bin/python3
"""The replay page of `forage-sim replay` in a real browser (Debian's headless
Chromium): it loads with no error, its counters at the end equal the trial's
deliveries and per-nest figures from `forage-sim run --json`, the keys and
buttons move it, and pictures at two times differ where robots moved. Every
profile, CPFA and MPFA.

Needs FORAGE_BIN (the directory of forage-sim) and FORAGE_SOURCE; skipped,
saying so, where no chromium is installed.
"""

import io
import json
import os
import subprocess
import tempfile
import time
import unittest

from PIL import Image, ImageChops

import headless_chromium

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
TINY_CPFA = os.path.join(SOURCE, "tests/data/tiny_cpfa.textproto")
TINY_MPFA = os.path.join(SOURCE, "tests/data/tiny_evolution.textproto")
GENOME = "pss: 0.3 prn: 0.01 usv: 0.3 risd: 0.5 rsf: 2 rlp: 5 rpd: 0.2\n"


def forage_sim(*args):
    return subprocess.run([os.path.join(BIN, "forage-sim"), *args], capture_output=True,
                          text=True, check=True)


@unittest.skipUnless(headless_chromium.find_chromium(),
                     "no chromium on PATH: the browser tests need Debian's chromium "
                     "(scripts/install-deps installs it)")
class ReplayInBrowser(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="forage-replay-")
        cls.genome = os.path.join(cls.tmp.name, "genome.textproto")
        with open(cls.genome, "w") as f:
            f.write(GENOME)
        cls.browser = headless_chromium.Browser().__enter__()

    @classmethod
    def tearDownClass(cls):
        cls.browser.__exit__(None, None, None)
        cls.tmp.cleanup()

    def replay(self, name, config, *sets, trial=1, seed=5):
        """Writes the replay of `trial`; returns its path and forage-sim run's figures of it."""
        page = os.path.join(self.tmp.name, name + ".html")
        forage_sim("replay", config, *sets, "--genome", self.genome, "--seed", str(seed),
                   "--trial", str(trial), "--out", page)
        report = json.loads(forage_sim("run", config, *sets, "--genome", self.genome, "--seed",
                                       str(seed), "--trials", str(trial + 1), "--json").stdout)
        return page, report["trials"][trial]

    def readout(self, page):
        return {key: page.evaluate(f"document.getElementById('{key}').textContent")
                for key in ("clock", "delivered", "per-nest", "picked", "targets-left")}

    def check_counters(self, name, config, *sets):
        path, trial = self.replay(name, config, *sets, trial=0)
        page = self.browser.open("file://" + path + "#t=0")
        self.assertEqual(self.readout(page)["delivered"], "0")
        page.key("End")  # step to the end
        end = self.readout(page)
        self.assertEqual(page.errors, [])
        self.assertEqual(int(end["delivered"]), trial["deliveries"], name)
        self.assertEqual([int(n) for n in end["per-nest"].split()], trial["deliveries_per_nest"],
                         name)
        self.assertEqual(int(end["picked"]), trial["pickups"], name)
        self.assertGreater(trial["deliveries"], 0, name)  # so that the check can fail
        return page

    def test_counters_at_the_end_are_the_trials(self):
        self.check_counters("spec_mpfa", TINY_MPFA)
        self.check_counters("spec_cpfa", TINY_CPFA)
        # The ARGoS profiles' robots are slower to their first delivery.
        longer = ("--set", "length_seconds=900")
        self.check_counters("cpfa_argos", TINY_CPFA, "--set", "model.profile=CPFA_ARGOS", *longer)
        self.check_counters("iant_cpfa", TINY_CPFA, "--set", "model.profile=IANT_ARGOS_CPFA",
                            *longer)
        self.check_counters("iant_mpfa", TINY_MPFA, "--set", "model.profile=IANT_ARGOS_MPFA",
                            *longer)

    def test_every_event_shows_at_its_tick(self):
        path, trial = self.replay("events", TINY_MPFA)
        page = self.browser.open("file://" + path + "#t=0")
        events = page.evaluate("JSON.stringify(JSON.parse(document.getElementById("
                               "'replay-data').textContent).events)")
        events = json.loads(events)
        first = next(i for i, k in enumerate(events["kind"]) if k == 1)
        tick = events["tick"][first]
        before = sum(1 for i, k in enumerate(events["kind"]) if k == 1 and events["tick"][i] < tick)
        page.evaluate(f"replay.seek({tick - 1})")
        self.assertEqual(int(self.readout(page)["delivered"]), before)
        page.evaluate(f"replay.seek({tick})")
        at = sum(1 for i, k in enumerate(events["kind"]) if k == 1 and events["tick"][i] <= tick)
        self.assertEqual(int(self.readout(page)["delivered"]), at)
        self.assertEqual(page.errors, [])

    def test_controls_move_it_and_pictures_differ_where_robots_moved(self):
        path, _ = self.replay("pictures", TINY_MPFA)
        page = self.browser.open("file://" + path + "#t=10")
        self.assertEqual(self.readout(page)["clock"], "10.0")
        early = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
        page.key("ArrowRight")  # one frame (0.25 s) on
        self.assertEqual(self.readout(page)["clock"], "10.3")
        page.key("ArrowLeft")
        self.assertEqual(self.readout(page)["clock"], "10.0")
        page.evaluate("replay.seek(120 / replay.d.tick_seconds)")
        late = Image.open(io.BytesIO(page.screenshot())).convert("RGB")
        canvas = page.evaluate("(() => { const r = document.getElementById('arena')"
                               ".getBoundingClientRect(); return [r.left, r.top, r.right, "
                               "r.bottom]; })()")
        box = tuple(int(v) for v in canvas)
        diff = ImageChops.difference(early.crop(box), late.crop(box)).convert("L")
        changed = sum(1 for v in diff.getdata() if v > 40)
        self.assertGreater(changed, 200, "the arena looks the same at 10 s and 120 s")
        # Outside the arena and its readout, nothing moves.
        legend = page.evaluate("(() => { const r = document.getElementById('legend')"
                               ".getBoundingClientRect(); return [r.left, r.top, r.right, "
                               "r.bottom]; })()")
        box = tuple(int(v) for v in legend)
        self.assertIsNone(ImageChops.difference(early.crop(box), late.crop(box)).getbbox())
        # Play runs the clock on.
        page.evaluate("replay.setPlaying(true)")
        deadline = time.monotonic() + 20
        while float(self.readout(page)["clock"]) <= 121 and time.monotonic() < deadline:
            time.sleep(0.1)
        self.assertGreater(float(self.readout(page)["clock"]), 121, "play did not run the clock")
        self.assertEqual(page.errors, [])

    def test_a_64_robot_replay_is_small_and_draws(self):
        path = os.path.join(self.tmp.name, "r64.html")
        forage_sim("replay", os.path.join(SOURCE, "configs/paper/scalability/mpfa_r64.textproto"),
                   "--out", path)
        self.assertLess(os.path.getsize(path), 5_000_000)
        with open(path, encoding="utf-8") as f:
            text = f.read()
        # Self-contained: nothing is fetched from anywhere.
        for marker in ("http://", "https://", "src=\"", "<link"):
            self.assertNotIn(marker, text)
        page = self.browser.open("file://" + path + "#t=end")
        self.assertEqual(page.errors, [])
        self.assertEqual(page.evaluate("replay.robots"), 64)
        # A page that would pass 5 MB is recorded with frames further apart, its events
        # still exact (unless --every is given).
        big = os.path.join(self.tmp.name, "r256.html")
        config = os.path.join(SOURCE, "configs/paper/scalability/mpfa_r64.textproto")
        sets = ["--set", "robots=256", "--set", "length_seconds=900"]
        made = forage_sim("replay", config, *sets, "--out", big)
        self.assertLess(os.path.getsize(big), 5_000_000)
        self.assertIn("frames every 0.5 s", made.stderr)
        trial = json.loads(forage_sim("run", config, *sets, "--trials", "1", "--json").stdout)
        page = self.browser.open("file://" + big + "#t=end")
        self.assertEqual(int(self.readout(page)["delivered"]), trial["trials"][0]["deliveries"])


if __name__ == "__main__":
    unittest.main()
