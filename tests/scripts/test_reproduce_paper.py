"""End to end: scripts/reproduce-paper on a tiny budget (two settings, a tiny GA, three
placements) writes the CSV, the eight figures and the report, the report quotes the CSV's
numbers, and a second run with the same seed recomputes nothing; an evaluation made by
another simulator build is redone; and a study killed mid-evolution resumes where it stopped.

Run by CTest as: /usr/bin/python3 -m unittest test_reproduce_paper, with FORAGE_BUILD set
to the build directory.
"""
import csv
import glob
import os
import json
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "reproduce-paper")
SETTINGS = "scalability/r4,adaptation/t128"


def reproduce_command(out, settings):
    return ["/usr/bin/python3", SCRIPT, "--budget", "tiny", "--out", out, "--settings", settings,
            "--build", os.environ.get("FORAGE_BUILD", os.path.join(ROOT, "build")),
            "--local-workers", "2"]


def reproduce(out, settings=SETTINGS):
    return subprocess.run(reproduce_command(out, settings), capture_output=True, text=True,
                          timeout=600)


def stored_evaluations(db):
    """(generation, individual, fitness) of every evaluation in a run.db; empty while the
    master has not made its tables yet."""
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
            return set(c.execute("SELECT generation, individual, fitness FROM evaluations"))
    except sqlite3.Error:
        return set()


def evaluation_counts(out):
    counts = {}
    for db in sorted(glob.glob(os.path.join(out, "runs", "*", "*", "run.db"))):
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as c:
            counts[db] = c.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
    return counts


def mtimes(out, pattern):
    return {p: os.stat(p).st_mtime_ns for p in glob.glob(os.path.join(out, pattern), recursive=True)}


class ReproducePaperTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.out = tempfile.mkdtemp(prefix="forage-reproduce-")
        cls.first = reproduce(cls.out)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.out, ignore_errors=True)

    def test_a_first_run_writes_the_csv_the_eight_figures_and_the_report(self):
        self.assertEqual(self.first.returncode, 0, self.first.stdout + self.first.stderr)
        for name in ["results.csv", "report.md", "arena_cpfa.png", "arena_mpfa.png"]:
            self.assertTrue(os.path.getsize(os.path.join(self.out, name)) > 0, name)
        figures = sorted(os.path.basename(p) for p in glob.glob(os.path.join(self.out, "fig_*.png")))
        self.assertEqual(len(figures), 8, figures)
        for f in figures:
            with open(os.path.join(self.out, f), "rb") as png:
                self.assertEqual(png.read(8), b"\x89PNG\r\n\x1a\n", f)
        with open(os.path.join(self.out, "results.csv")) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(len(rows), 4)  # 2 settings x CPFA, MPFA
        self.assertEqual({r["algorithm"] for r in rows}, {"CPFA", "MPFA"})

    def test_b_the_report_quotes_the_numbers_of_the_csv(self):
        with open(os.path.join(self.out, "results.csv")) as f:
            rows = list(csv.DictReader(f))
        with open(os.path.join(self.out, "report.md")) as f:
            report = f.read().splitlines()
        for r in rows:
            line = next((l for l in report if l.startswith(f"| {r['study']} | {r['algorithm']} | {r['robots']} | {r['targets']} |")), None)
            self.assertIsNotNone(line, f"no report row for {r['study']} {r['algorithm']}")
            for metric in ["rate", "collision", "travel", "search"]:
                self.assertIn(f"{r[metric + '_mean']} ± {r[metric + '_sd']}", line, metric)
        self.assertTrue(any(l.startswith("## The paper's claims") for l in report))
        self.assertTrue(any("holds" in l for l in report))
        # Only r4 of the scalability study ran: its claim about 64 robots is not tested.
        line = next(l for l in report if "largest scalability gain" in l)
        self.assertIn("| not tested |", line)

    def test_b2_the_report_names_the_default_profile(self):
        with open(os.path.join(self.out, "report.md")) as f:
            self.assertIn("Model profile **SPEC**", f.read())

    def test_b3_a_profile_run_writes_its_configs_names_it_and_keeps_its_directory(self):
        out = tempfile.mkdtemp(prefix="forage-reproduce-profile-")
        try:
            cmd = reproduce_command(out, "scalability/r4") + ["--profile", "IANT_ARGOS"]
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
            self.assertEqual(done.returncode, 0, done.stdout + done.stderr)
            with open(os.path.join(out, "report.md")) as f:
                self.assertIn("Model profile **IANT_ARGOS** (MPFA IANT_ARGOS_MPFA, CPFA IANT_ARGOS_CPFA",
                              f.read())
            configs = glob.glob(os.path.join(out, "configs", "**", "*.textproto"), recursive=True)
            self.assertEqual(len(configs), 2, configs)
            for c in configs:
                with open(c) as f:
                    self.assertRegex(f.read(), r"model \{ profile: IANT_ARGOS_(MPFA|CPFA) \}")
            # The directory belongs to that profile: another one is refused, nothing is lost.
            other = subprocess.run(reproduce_command(out, "scalability/r4"), capture_output=True,
                                   text=True, timeout=600)
            self.assertNotEqual(other.returncode, 0)
            self.assertIn("Use another --out", other.stderr)
        finally:
            shutil.rmtree(out, ignore_errors=True)

    def test_c_a_second_run_with_the_same_seed_recomputes_nothing(self):
        counts = evaluation_counts(self.out)
        self.assertEqual(len(counts), 4)
        evaluations = mtimes(self.out, "evaluations/**/*.json")
        pictures = mtimes(self.out, "arena_*.png")
        second = reproduce(self.out)
        self.assertEqual(second.returncode, 0, second.stdout + second.stderr)
        self.assertEqual(second.stdout.count("skipped"), 4 + 4 + 2, second.stdout)
        self.assertNotIn("evolving", second.stdout)
        self.assertEqual(evaluation_counts(self.out), counts)
        self.assertEqual(mtimes(self.out, "evaluations/**/*.json"), evaluations)
        self.assertEqual(mtimes(self.out, "arena_*.png"), pictures)

    def test_d_an_evaluation_or_picture_made_by_another_simulator_build_is_redone(self):
        metas = sorted(glob.glob(os.path.join(self.out, "evaluations", "**", "*.json.meta"),
                                 recursive=True))
        self.assertEqual(len(metas), 4)
        with open(metas[0]) as f:
            meta = json.load(f)
        self.assertTrue(meta["forage_sim"].startswith("forage-sim "), meta)
        meta["forage_sim"] = "forage-sim 0.0.0-000000000000-Release"
        with open(metas[0], "w") as f:
            json.dump(meta, f)
        picture_meta = os.path.join(self.out, "arena_cpfa.png.meta")
        with open(picture_meta) as f:
            drawn = json.load(f)
        self.assertTrue(drawn["forage_sim"].startswith("forage-sim "), drawn)
        drawn["forage_sim"] = "forage-sim 0.0.0-000000000000-Release"
        with open(picture_meta, "w") as f:
            json.dump(drawn, f)
        third = reproduce(self.out)
        self.assertEqual(third.returncode, 0, third.stdout + third.stderr)
        evaluate_lines = [l for l in third.stdout.splitlines() if l.startswith("[evaluate")]
        self.assertEqual(len(evaluate_lines), 4, third.stdout)
        self.assertEqual(sum("skipped" not in l for l in evaluate_lines), 1, third.stdout)
        with open(metas[0]) as f:
            self.assertNotEqual(json.load(f)["forage_sim"], meta["forage_sim"])
        render_lines = [l for l in third.stdout.splitlines() if l.startswith("[render]")]
        self.assertEqual(len(render_lines), 2, third.stdout)
        self.assertEqual(sum("skipped" not in l for l in render_lines), 1, third.stdout)  # cpfa
        with open(picture_meta) as f:
            self.assertNotEqual(json.load(f)["forage_sim"], drawn["forage_sim"])


class InterruptedStudyTest(unittest.TestCase):
    def test_a_study_killed_mid_evolution_resumes_and_keeps_what_it_stored(self):
        out = tempfile.mkdtemp(prefix="forage-reproduce-killed-")
        self.addCleanup(shutil.rmtree, out, True)
        settings = "scalability/r4"
        study = subprocess.Popen(reproduce_command(out, settings), stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL, start_new_session=True)
        # Kill the script, its master and workers (one process group) as soon as an
        # evolution has stored an evaluation but not finished.
        interrupted, stored = None, set()
        deadline = time.monotonic() + 120
        while interrupted is None and time.monotonic() < deadline and study.poll() is None:
            for db in glob.glob(os.path.join(out, "runs", "*", "*", "run.db")):
                run_dir = os.path.dirname(db)
                if not os.path.exists(os.path.join(run_dir, "best.json")) and stored_evaluations(db):
                    interrupted = run_dir
            time.sleep(0.001)
        os.killpg(study.pid, signal.SIGKILL)
        study.wait()
        self.assertIsNotNone(interrupted, "the study finished before it could be interrupted")
        self.assertFalse(os.path.exists(os.path.join(interrupted, "best.json")))
        stored = stored_evaluations(os.path.join(interrupted, "run.db"))
        self.assertTrue(stored)

        again = reproduce(out, settings)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        name = f"scalability/{os.path.basename(interrupted)}"
        self.assertIn(f"{name}: resuming the interrupted run", again.stdout)
        self.assertTrue(os.path.exists(os.path.join(interrupted, "best.json")))
        # What was stored before the kill is still there, unchanged, and the study is whole.
        self.assertLessEqual(stored, stored_evaluations(os.path.join(interrupted, "run.db")))
        with open(os.path.join(out, "results.csv")) as f:
            self.assertEqual(len(list(csv.DictReader(f))), 2)  # r4 x CPFA, MPFA


class FitnessCountTest(unittest.TestCase):
    """reproduce-paper's table of what each profile's fitness counts is the simulator's."""

    def test_each_profile_counts_what_the_simulator_says(self):
        sys.path.insert(0, os.path.join(ROOT, "scripts"))
        from importlib.machinery import SourceFileLoader
        script = SourceFileLoader("reproduce_paper", SCRIPT).load_module()
        sim = os.path.join(os.environ.get("FORAGE_BUILD", os.path.join(ROOT, "build")), "bin",
                           "forage-sim")
        config = os.path.join(ROOT, "configs", "paper", "scalability", "mpfa_r4.textproto")
        for profile, count in script.FITNESS_COUNT.items():
            run = subprocess.run([sim, "run", config, "--set", f"model.profile={profile}",
                                  "--set", "length_seconds=1", "--trials", "1", "--json"],
                                 capture_output=True, text=True, check=True)
            model = json.loads(run.stdout)["setting"]["model"]
            self.assertEqual(model["fitness_count"].lower(), count, profile)


class StudyProjectionTest(unittest.TestCase):
    """The full budget's projection benches every paper setting under the profile it runs."""

    def setUp(self):
        sys.path.insert(0, os.path.join(ROOT, "scripts"))
        import study_projection
        self.projection = study_projection

    @staticmethod
    def stand_in(tmp, body):
        """A forage-sim stand-in in `tmp`: a shell script of `body`, where {log} names the
        file it may append its calls to. Returns (its path, the log's path)."""
        log = os.path.join(tmp, "calls")
        fake = os.path.join(tmp, "forage-sim")
        with open(fake, "w") as f:
            f.write("#!/bin/sh\n" + body.format(log=log))
        os.chmod(fake, 0o755)
        return fake, log

    def test_a_bench_on_a_busy_machine_says_so(self):
        self.assertEqual(self.projection.busy_note(0.05), "")
        self.assertEqual(self.projection.busy_note(None), "")
        self.assertIn("the machine was busy", self.projection.busy_note(0.4))
        with tempfile.TemporaryDirectory() as tmp:
            # A stand-in that waits, while another process spins on a core.
            fake, _ = self.stand_in(tmp, "sleep 0.1\necho \"robot-ticks per second: 1e6\"\n")
            spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
            try:
                busy = self.projection.project(fake, workers=1)
            finally:
                spinner.kill()
                spinner.wait()
        self.assertGreater(busy["other_load"], self.projection.BUSY_SHARE)
        self.assertIn("the machine was busy", busy["busy_note"])

    def test_each_setting_is_benched_under_its_profile(self):
        with tempfile.TemporaryDirectory() as tmp:
            # A stand-in that records its arguments and is twice as slow under a profile.
            fake, log = self.stand_in(
                tmp, "echo \"$@\" >> {log}\n"
                "case \"$*\" in *model.profile=*) r=1e6;; *) r=2e6;; esac\n"
                "echo \"robot-ticks per second: $r\"\n")
            spec = self.projection.project(fake, workers=2)
            iant = self.projection.project(
                fake, workers=2, profiles={"mpfa": "IANT_ARGOS_MPFA", "cpfa": "IANT_ARGOS_CPFA"})
            calls = open(log).read().splitlines()
        configs = self.projection.paper_configs()
        # Each setting is benched by both workers at once, and their rates add up.
        self.assertEqual(len(calls), 2 * 2 * len(configs))
        for line in calls[:2 * len(configs)]:
            self.assertNotIn("--set", line)
        for config, line in zip([c for c in configs for _ in range(2)], calls[2 * len(configs):]):
            algorithm = os.path.basename(config).split("_")[0]
            self.assertIn(config, line)
            self.assertIn(f"--set model.profile=IANT_ARGOS_{algorithm.upper()}", line)
        self.assertEqual(spec["robot_ticks"], iant["robot_ticks"])
        self.assertAlmostEqual(spec["seconds"], spec["robot_ticks"] / (2e6 + 2e6))
        self.assertAlmostEqual(iant["seconds"], 2 * spec["seconds"])

    def test_rounds_take_turns_and_keep_each_settings_best(self):
        with tempfile.TemporaryDirectory() as tmp:
            # A stand-in whose speed changes from round to round (1, 3, 2 M); one worker,
            # so rounds are 20 calls.
            fake, log = self.stand_in(
                tmp, "echo \"$2\" >> {log}\n"
                "n=$(wc -l < {log})\n"
                "echo \"robot-ticks per second: $(( (n - 1) / 20 * 2 % 3 + 1 ))e6\"\n")
            result = self.projection.project(fake, workers=1, rounds=3)
            calls = open(log).read().splitlines()
        configs = self.projection.paper_configs()
        self.assertEqual(len(configs), 20)  # the stand-in counts calls per round of 20
        self.assertEqual(calls, configs * 3)  # each round benches every setting in turn
        for setting in result["settings"]:
            self.assertEqual(setting["rate"], 3e6)
        self.assertAlmostEqual(result["seconds"], result["robot_ticks"] / 3e6)

    def test_concurrent_benches_are_pinned_one_to_a_cpu(self):
        if not hasattr(os, "sched_getaffinity"):
            self.skipTest("no CPU affinity here")
        cpus = self.projection.bench_cpus(2)
        self.assertEqual(len(cpus), 2)
        if len(os.sched_getaffinity(0)) >= 2:
            self.assertNotEqual(cpus[0], cpus[1])
        # Each child reports the CPUs it may run on (/proc/self/status).
        cmd = ["grep", "^Cpus_allowed_list:", "/proc/self/status"]
        outs = self.projection.run_pinned([cmd, cmd], cpus)
        self.assertEqual([o.split()[1] for o in outs], [str(c) for c in cpus])


if __name__ == "__main__":
    unittest.main()
