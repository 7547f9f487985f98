#!/usr/bin/python3
"""The Python module `forage` against the command-line tools it stands beside:
configs load and fail exactly as forage-sim loads them, evaluate() and run()
give forage-sim run's trials bit for bit, record() sees every event of the
same trial, and bad genomes are refused by name before any trial runs.

Needs PYTHONPATH with the built module, FORAGE_BIN (the directory of
forage-sim) and FORAGE_SOURCE (the source tree).
"""

import json
import math
import os
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

import forage

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
TINY_CPFA = os.path.join(SOURCE, "tests/data/tiny_cpfa.textproto")
TINY_MPFA = os.path.join(SOURCE, "tests/data/tiny_evolution.textproto")

DEFAULT = [0.504, 0.001, 0.1222, 0.28, 4.27, 3.75, 0.03]
NEAR = [0.55, 0.002, 0.13, 0.3, 4.0, 3.5, 0.04]
POOR = [0.05, 0.04, 1.2, 1.5, 0.5, 0.5, 0.9]


def forage_sim(*args, check=True):
    return subprocess.run([os.path.join(BIN, "forage-sim"), *args], capture_output=True,
                          text=True, check=check)


def genome_file(directory, genes, name):
    path = os.path.join(directory, name + ".json")
    with open(path, "w") as f:
        json.dump(dict(zip(forage.GENE_NAMES, genes)), f)
    return path


def sets_args(sets):
    args = []
    for field, value in sets.items():
        args += ["--set", f"{field}={value}"]
    return args


class GeneTable(unittest.TestCase):
    def test_matches_the_one_table(self):
        with open(os.path.join(SOURCE, "sim_core/genes.json")) as f:
            table = json.load(f)
        rows = table["genes"] if isinstance(table, dict) else table
        self.assertEqual(forage.GENE_NAMES, tuple(g["name"] for g in rows))
        for mine, theirs in zip(forage.GENES, rows):
            self.assertEqual(mine["lower"], theirs["lower"])
            self.assertEqual(mine["upper"], theirs["upper"])
            self.assertEqual(mine["unit"], theirs["unit"])

    def test_build_id_is_forage_sims(self):
        out = forage_sim("--version").stdout
        self.assertIn(forage.BUILD_ID, out)


class LoadConfig(unittest.TestCase):
    def test_fields_read_like_the_text_proto(self):
        config = forage.load_config(TINY_MPFA, set={"robots": 6, "model.robot_radius": 0.1})
        self.assertEqual(config.robots, 6)
        self.assertEqual(config.model.robot_radius, 0.1)
        self.assertEqual(config.algorithm, "MPFA")
        self.assertEqual(config.ga.population, 8)
        self.assertEqual(config.model.profile, "SPEC")  # a default, filled in
        self.assertIn("robots: 6", config.text)
        self.assertEqual(config.to_dict()["ga"]["trials"], 2)

    def test_profile_defaults_are_filled_in(self):
        spec = forage.load_config(TINY_CPFA)
        argos = forage.load_config(TINY_CPFA, set={"model.profile": "CPFA_ARGOS"})
        self.assertEqual(argos.model.profile, "CPFA_ARGOS")
        self.assertNotEqual(spec.model.to_dict(), argos.model.to_dict())

    def test_text_loads_like_a_file(self):
        with open(TINY_CPFA) as f:
            text = f.read()
        self.assertEqual(forage.load_config(text).to_dict(),
                         forage.load_config(TINY_CPFA).to_dict())

    def test_errors_are_the_command_lines(self):
        with self.assertRaises(forage.ConfigError) as caught:
            forage.load_config(TINY_CPFA, set={"robots": 0})
        cli = forage_sim("run", TINY_CPFA, "--set", "robots=0", check=False)
        self.assertEqual(cli.returncode, 2)
        self.assertEqual(str(caught.exception), cli.stderr.strip())
        self.assertIn("robots", caught.exception.errors[0]["field"])
        self.assertIsInstance(caught.exception, ValueError)

    def test_file_errors_name_the_line(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "bad.textproto")
            with open(path, "w") as f:
                f.write("algorithm: MPFA\nrobots: -3\n")
            with self.assertRaises(forage.ConfigError) as caught:
                forage.load_config(path)
            cli = forage_sim("run", path, check=False)
            self.assertEqual(str(caught.exception), cli.stderr.strip())
            self.assertEqual(caught.exception.errors[0]["line"], 2)

    def test_missing_file_and_mistyped_field(self):
        with self.assertRaises(forage.ConfigError) as caught:
            forage.load_config("no/such/config.textproto")
        self.assertIn("no/such/config.textproto", str(caught.exception))
        config = forage.load_config(TINY_CPFA)
        with self.assertRaises(AttributeError) as typo:
            config.robts
        self.assertIn("did you mean 'robots'", str(typo.exception))
        with self.assertRaises(TypeError):
            forage.load_config(TINY_CPFA, set={"robots": [1, 2]})


class EvaluateIsForageSim(unittest.TestCase):
    """evaluate() row i equals `forage-sim run --genome G_i --seed S --trials T`."""

    def check_setting(self, config_path, sets, genomes, trials, seed):
        config = forage.load_config(config_path, set=sets)
        counts = forage.evaluate(config, np.array(genomes), trials=trials, seed=seed, threads=2)
        self.assertEqual(counts.shape, (len(genomes), trials))
        self.assertEqual(counts.dtype, np.int32)
        noun = "pickups" if config.model.fitness_count == "PICKUPS" else "deliveries"
        with tempfile.TemporaryDirectory() as tmp:
            for i, genes in enumerate(genomes):
                path = genome_file(tmp, genes, f"g{i}")
                cli = forage_sim("run", config_path, *sets_args(sets), "--genome", path, "--seed",
                                 str(seed), "--trials", str(trials), "--json")
                report = json.loads(cli.stdout)
                self.assertEqual(list(counts[i]), [t[noun] for t in report["trials"]],
                                 f"genome {i}")
        return counts

    def test_spec_mpfa(self):
        counts = self.check_setting(TINY_MPFA, {}, [DEFAULT, NEAR, POOR], 3, 11)
        self.assertGreater(counts.sum(), 0)

    def test_argos_profiles(self):
        self.check_setting(TINY_CPFA, {"model.profile": "CPFA_ARGOS", "robots": 4},
                           [DEFAULT, NEAR], 2, 3)
        self.check_setting(TINY_MPFA, {"model.profile": "IANT_ARGOS_MPFA", "robots": 4},
                           [DEFAULT], 2, 5)

    def test_threads_and_forms_do_not_change_results(self):
        config = forage.load_config(TINY_CPFA)
        one = forage.evaluate(config, np.array([DEFAULT, POOR]), trials=3, threads=1)
        two = forage.evaluate(config, [dict(zip(forage.GENE_NAMES, g)) for g in (DEFAULT, POOR)],
                              trials=3, threads=2)
        np.testing.assert_array_equal(one, two)
        single = forage.evaluate(config, np.array(POOR), trials=3)
        np.testing.assert_array_equal(single[0], one[1])
        # The config's seed and trials are the defaults.
        np.testing.assert_array_equal(forage.evaluate(config, [DEFAULT]),
                                      forage.evaluate(config, [DEFAULT], trials=config.trials,
                                                      seed=config.seed))

    def test_gil_is_released_while_trials_run(self):
        config = forage.load_config(TINY_MPFA, set={"robots": 16, "length_seconds": 600})
        done = threading.Event()
        result = {}

        def work():
            started = time.monotonic()
            forage.evaluate(config, np.array([DEFAULT] * 16), trials=4, threads=1)
            result["seconds"] = time.monotonic() - started
            done.set()

        worker = threading.Thread(target=work)
        ticks = 0
        worker.start()
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)
        worker.join()
        # With the GIL held for the whole call this loop could not run at all
        # while the trials ran; it ran at least every 20 ms.
        self.assertGreater(ticks, result["seconds"] / 0.02)


class RunIsForageSimJson(unittest.TestCase):
    def test_same_document(self):
        config = forage.load_config(TINY_MPFA)
        mine = forage.run(config, NEAR, seeds=9, trials=3)
        with tempfile.TemporaryDirectory() as tmp:
            path = genome_file(tmp, NEAR, "near")
            cli = json.loads(forage_sim("run", TINY_MPFA, "--genome", path, "--seed", "9",
                                        "--trials", "3", "--json").stdout)
        # forage-sim writes 64-bit integers as JSON strings; the module as ints.
        cli["seed"] = int(cli["seed"])
        cli["setting"]["seed"] = int(cli["setting"]["seed"])
        for t in cli["trials"]:
            t["seed"] = int(t["seed"])
        self.assertEqual(mine, cli)

    def test_explicit_trial_seeds(self):
        config = forage.load_config(TINY_CPFA)
        by_seed = forage.run(config, seeds=4, trials=2)
        seeds = [t["seed"] for t in by_seed["trials"]]
        explicit = forage.run(config, seeds=seeds)
        self.assertNotIn("seed", explicit)
        self.assertEqual(explicit["trials"], by_seed["trials"])
        with self.assertRaises(ValueError):
            forage.run(config, seeds=seeds, trials=3)
        with self.assertRaises(ValueError):
            forage.run(config, seeds=-1)


class Record(unittest.TestCase):
    def check_trial(self, config, seed, every):
        trial = forage.record(config, NEAR, seed=seed, every=every)
        report = forage.run(config, NEAR, seeds=seed, trials=1)["trials"][0]
        frames, robots = trial["x"].shape
        self.assertEqual(robots, config.robots)
        self.assertEqual(trial["tick"][0], 0)
        self.assertEqual(trial["tick"][-1], trial["total_ticks"])
        self.assertTrue(np.all(np.diff(trial["tick"]) > 0))
        for key in ("y", "heading", "state", "carrying", "avoiding", "informed"):
            self.assertEqual(trial[key].shape, (frames, robots), key)
        self.assertEqual(trial["waypoint_begin"].shape, (frames + 1,))
        self.assertEqual(trial["waypoint_begin"][-1], len(trial["waypoint_x"]))
        # The same trial as run()'s: its counts, and each event at its tick.
        self.assertEqual(trial["deliveries"], report["deliveries"])
        self.assertEqual(trial["pickups"], report["pickups"])
        kinds = trial["event_kind"]
        self.assertEqual(int((kinds == 0).sum()), report["pickups"])
        self.assertEqual(int((kinds == 1).sum()), report["deliveries"])
        self.assertEqual(list(trial["deliveries_per_nest"][-1]), report["deliveries_per_nest"])
        delivered = np.bincount(trial["event_nest"][kinds == 1], minlength=len(trial["nests"]))
        self.assertEqual(list(delivered), report["deliveries_per_nest"])
        # Every picked target vanishes at its pickup's tick.
        picked = trial["event_target"][kinds == 0]
        self.assertTrue(np.all(picked >= 0))
        np.testing.assert_array_equal(trial["target_taken_tick"][picked],
                                      trial["event_tick"][kinds == 0])
        self.assertEqual(int((trial["target_taken_tick"] >= 0).sum()), report["pickups"])
        self.assertEqual(trial["targets_left"][-1], len(trial["targets"]) - report["pickups"])
        # Robots stay in the arena, and their states are the three modes.
        half = trial["arena_size"] / 2
        self.assertTrue(np.all(np.abs(trial["x"]) <= half) and np.all(np.abs(trial["y"]) <= half))
        self.assertTrue(set(np.unique(trial["state"])) <= {0, 1, 2})
        return trial

    def test_spec_cpfa_and_mpfa(self):
        self.check_trial(forage.load_config(TINY_CPFA), 3, 1.0)
        trial = self.check_trial(forage.load_config(TINY_MPFA), 4, 0.5)
        self.assertEqual(len(trial["nests"]), 4)
        self.assertEqual(trial["tick"][1], 8)  # 0.5 s at 16 ticks per second

    def test_argos_profiles(self):
        for profile in ("CPFA_ARGOS", "IANT_ARGOS_CPFA"):
            self.check_trial(forage.load_config(TINY_CPFA, set={"model.profile": profile,
                                                                "robots": 4}), 2, 2.0)
        self.check_trial(forage.load_config(TINY_MPFA, set={"model.profile": "IANT_ARGOS_MPFA",
                                                            "robots": 4}), 2, 2.0)

    def test_events_do_not_depend_on_the_frame_interval(self):
        config = forage.load_config(TINY_MPFA)
        fine = forage.record(config, NEAR, seed=6, every=1 / 16)
        coarse = forage.record(config, NEAR, seed=6, every=30)
        for key in ("event_tick", "event_robot", "event_kind", "event_target", "event_nest"):
            np.testing.assert_array_equal(fine[key], coarse[key], key)
        self.assertEqual(len(fine["tick"]), fine["total_ticks"] + 1)
        # A coarse frame is the fine frame of the same tick.
        rows = np.searchsorted(fine["tick"], coarse["tick"])
        np.testing.assert_array_equal(fine["x"][rows], coarse["x"])
        with self.assertRaises(ValueError):
            forage.record(config, every=0.01)


class TrajectoryFile(unittest.TestCase):
    """`forage-sim run --trajectory FILE.npz` holds forage.record()'s arrays."""

    def test_same_arrays_as_record(self):
        config = forage.load_config(TINY_MPFA)
        with tempfile.TemporaryDirectory() as tmp:
            genome = genome_file(tmp, NEAR, "near")
            path = os.path.join(tmp, "trial.npz")
            forage_sim("run", TINY_MPFA, "--genome", genome, "--seed", "5", "--trials", "2",
                       "--trajectory", path, "--trajectory-every", "0.5")
            with np.load(path) as npz:
                stored = {key: npz[key] for key in npz.files}
        recorded = forage.record(config, NEAR, seed=5, every=0.5)
        self.assertEqual(str(stored.pop("schema")), recorded.pop("schema"))
        genome = recorded.pop("genome")
        np.testing.assert_array_equal(stored.pop("genome"), [genome[g] for g in forage.GENE_NAMES])
        self.assertEqual(sorted(stored), sorted(recorded))
        for key, value in recorded.items():
            np.testing.assert_array_equal(stored[key], value, key)
            if isinstance(value, np.ndarray):
                self.assertEqual(stored[key].dtype, value.dtype, key)

    def test_bad_paths_are_refused_before_trials_run(self):
        with tempfile.TemporaryDirectory() as tmp:
            for args, text in (([os.path.join(tmp, "t.csv")], "must be .npz"),
                               ([os.path.join(tmp, "no/dir/t.npz")], "--trajectory"),
                               ([os.path.join(tmp, "t.npz"), "--trajectory-every", "0.01"],
                                "shorter than one tick")):
                cli = forage_sim("run", TINY_CPFA, "--trajectory", *args, check=False)
                self.assertEqual(cli.returncode, 2, cli.stderr)
                self.assertIn(text, cli.stderr)
                self.assertEqual(cli.stdout, "")


class BadGenomes(unittest.TestCase):
    def setUp(self):
        self.config = forage.load_config(TINY_CPFA)

    def refused(self, genomes, *expected):
        with self.assertRaises(ValueError) as caught:
            forage.evaluate(self.config, genomes, trials=1)
        for text in expected:
            self.assertIn(text, str(caught.exception))

    def test_each_is_named(self):
        bad_usv = list(DEFAULT)
        bad_usv[2] = 3.0
        self.refused(np.array([DEFAULT, bad_usv]), "genomes[1].usv")
        nan = list(DEFAULT)
        nan[0] = math.nan
        self.refused(np.array([nan]), "genomes[0].pss")
        self.refused(np.zeros((2, 6)), "shape (n, 7)", "(2, 6)")
        genes = dict(zip(forage.GENE_NAMES, DEFAULT))
        del genes["rpd"]
        self.refused([genes], "genomes[0].rpd", "missing")
        genes = dict(zip(forage.GENE_NAMES, DEFAULT), psss=0.5)
        self.refused([genes], "did you mean 'pss'")
        with self.assertRaises(TypeError):
            forage.evaluate(self.config, "pss: 0.5")
        with self.assertRaises(TypeError):
            forage.evaluate("not a config", [DEFAULT])
        with self.assertRaises(ValueError):
            forage.evaluate(self.config, [DEFAULT], trials=0)
        with self.assertRaises(ValueError):
            forage.evaluate(self.config, [DEFAULT], threads=0)
        with self.assertRaises(ValueError):
            forage.evaluate(self.config, [DEFAULT], seed=2**64)


if __name__ == "__main__":
    unittest.main()
