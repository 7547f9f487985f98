#!/usr/bin/python3
"""Reads a forage run directory into pandas, with no protobuf: for notebooks and scripts.

    import sys; sys.path.insert(0, "scripts")   # or copy this file next to your notebook
    import forage_run
    run = "runs/demo-2026-12-16"
    forage_run.info(run)           # dict: run_id, config_name, seed (int), build_id, ...
    forage_run.generations(run)    # DataFrame: one row per generation (history.csv's columns)
    forage_run.evaluations(run)    # DataFrame: one row per evaluated genome (genes, fitness, ...)
    forage_run.trials(run)         # DataFrame: one row per trial of every evaluation
    forage_run.validations(run)    # DataFrame: the validation step, one row per candidate
    forage_run.progress(run)       # DataFrame: progress.jsonl, one row per stored generation
    forage_run.best(run)           # dict: best.json, seeds as int

run.db is opened read-only (a running evolution is not disturbed); a finished or
stopped run is read without any lock or -shm file, so that a read-only copy of it
(or a user who may not write the directory) reads it too. Its genes,
fitness and statistics are typed SQL columns and views (docs/outputs.md), read
with pandas.read_sql; the per-trial figures, stored as protobuf, come from
`forage-master export --format trials` (FORAGE_MASTER, else forage-master on
PATH, else build/bin/forage-master of this checkout). Needs Debian's
python3-pandas (run with /usr/bin/python3).
"""

import fcntl
import io
import json
import os
import shutil
import sqlite3
import subprocess
import urllib.parse

import pandas as pd

__all__ = ["info", "generations", "evaluations", "validations", "trials", "progress", "best"]

GENES = ["pss", "prn", "usv", "risd", "rsf", "rlp", "rpd"]
_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _master_running(run_dir):
    """Whether a master holds RUN_DIR/lock now (as `forage-master status` tests it)."""
    try:
        fd = os.open(os.path.join(run_dir, "lock"), os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        return False
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # and with it the shared lock, if taken


def _connect(run_dir):
    path = os.path.join(run_dir, "run.db")
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{run_dir}: no run.db (not a forage run directory?)")
    uri = "file:" + urllib.parse.quote(os.path.abspath(path))
    wal = path + "-wal"
    if (not _master_running(run_dir) and
            (not os.path.exists(wal) or os.path.getsize(wal) == 0)):
        # No master writes it and every commit is in run.db itself: read the
        # file as it stands, taking no lock and making no -shm, so that a
        # read-only copy (or a reader without write access) reads it too.
        return sqlite3.connect(uri + "?immutable=1", uri=True)
    db = sqlite3.connect(uri + "?mode=ro", uri=True)
    try:
        db.execute("SELECT count(*) FROM sqlite_master").fetchone()
    except sqlite3.OperationalError as e:
        db.close()
        raise PermissionError(
            f"{run_dir}: cannot read run.db ({e}): its write-ahead log (run.db-wal) holds commits "
            "that only a reader allowed to write the directory can read; read it where you may "
            "write, or after `forage-master resume` has finished it") from e
    return db


def _query(run_dir, sql):
    db = _connect(run_dir)
    try:
        return pd.read_sql(sql, db)
    finally:
        db.close()


def info(run_dir):
    """The run's identity: run_id, config_name, seed (int), build_id, created_utc, config_text."""
    row = _query(run_dir, "SELECT * FROM run_info").iloc[0].to_dict()
    row["seed"] = int(row["seed"])
    return row


def generations(run_dir):
    """One row per stored generation: statistics and that generation's best genes."""
    return _query(run_dir, "SELECT * FROM generation_summary ORDER BY generation")


def evaluations(run_dir):
    """One row per stored evaluation: generation, individual, genes, fitness, worker, seconds."""
    columns = ", ".join(["generation", "individual"] + GENES + ["fitness", "worker", "seconds"])
    return _query(run_dir, f"SELECT {columns} FROM evaluations ORDER BY generation, individual")


def validations(run_dir):
    """The validation step: one row per candidate (the evaluation it was chosen from, its genes,
    fitness = mean fitness count over the validation trials). Empty before it ran."""
    columns = ["generation", "individual"] + GENES + ["fitness", "worker", "seconds"]
    db = _connect(run_dir)
    try:
        present = db.execute("SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND "
                             "name = 'validations'").fetchone()[0]
        if not present:  # a store made before the validation step
            return pd.DataFrame(columns=columns)
        return pd.read_sql(f"SELECT {', '.join(columns)} FROM validations "
                           "ORDER BY fitness DESC, generation, individual", db)
    finally:
        db.close()


def _forage_master():
    for candidate in (os.environ.get("FORAGE_MASTER"), shutil.which("forage-master"),
                      os.path.join(_ROOT, "build", "bin", "forage-master")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    raise FileNotFoundError("forage-master not found: set FORAGE_MASTER or put it on PATH")


def trials(run_dir):
    """One row per trial of every evaluation: seed (uint64), deliveries, pickups, times in s."""
    text = subprocess.run([_forage_master(), "export", run_dir, "--format", "trials"],
                          check=True, capture_output=True, text=True).stdout
    # Seeds are 64-bit unsigned: read as text, then as Python ints (exact).
    df = pd.read_csv(io.StringIO(text), dtype={"seed": str}, float_precision="round_trip")
    df["seed"] = df["seed"].map(int).astype("uint64")
    return df


def progress(run_dir):
    """progress.jsonl as a DataFrame (one row per generation stored, over every session)."""
    path = os.path.join(run_dir, "progress.jsonl")
    rows = []
    with open(path) as f:
        for line in f:
            try:
                rows.append(json.loads(line))
            except json.JSONDecodeError:
                break  # a line cut short by a crash: only ever the last
    return pd.DataFrame(rows)


def best(run_dir):
    """best.json as a dict, with provenance.seed as an int."""
    with open(os.path.join(run_dir, "best.json")) as f:
        data = json.load(f)
    data["provenance"]["seed"] = int(data["provenance"]["seed"])
    return data


if __name__ == "__main__":
    # A module for notebooks, not a command: run as one, it says how to use it.
    import sys

    print(__doc__.strip())
    sys.exit(0 if sys.argv[1:] in ([], ["--help"], ["-h"]) else 2)
