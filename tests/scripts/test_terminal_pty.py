"""forage-master on a terminal: the live bar, the master's log records and the per-generation
lines share the terminal without garbling one another while local workers run (their output
goes to RUN_DIR/workers.log), everything is also in RUN_DIR/master.log, and --quiet leaves
only the result.

  FORAGE_BIN=build/bin FORAGE_SOURCE=. python3 -m unittest test_terminal_pty
"""
import os
import pty
import re
import shutil
import subprocess
import tempfile
import unittest

BIN = os.environ.get("FORAGE_BIN", "build/bin")
SOURCE = os.environ.get("FORAGE_SOURCE", ".")
CONFIG = os.path.join(SOURCE, "tests", "data", "tiny_evolution.textproto")

BAR = re.compile(r"^  generation \d+ \[[#.]+\] \d+/\d+, \d+ worker\(s\)$")
RECORD = re.compile(r"^\[\d\d:\d\d:\d\d\.\d{3}\] \[(info|warning|error)\] \S")
PROGRESS = re.compile(r"^generation +\d+/\d+ +best ")
FINISHED = re.compile(r"^finished: best genome in ")


def run_on_terminal(args):
    """Runs forage-master with a pseudo-terminal as stdin, stdout and stderr; returns
    (exit code, everything it wrote)."""
    pid, fd = pty.fork()
    if pid == 0:
        os.execv(os.path.join(BIN, "forage-master"), ["forage-master", *args])
    chunks = []
    while True:
        try:
            data = os.read(fd, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    _, status = os.waitpid(pid, 0)
    os.close(fd)
    return os.waitstatus_to_exitcode(status), b"".join(chunks).decode("utf-8", "replace")


def garbled_segments(output):
    """Pieces of what reached the terminal that are neither a whole bar, record, progress
    line or result line: the marks of two writers mixed in one line."""
    bad = []
    for line in output.replace("\r\n", "\n").split("\n"):
        for segment in line.replace("\x1b[K", "").split("\r"):
            if segment.strip() and not any(p.match(segment)
                                           for p in (BAR, RECORD, PROGRESS, FINISHED)):
                bad.append(segment)
    return bad


class TerminalTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="forage-pty-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_bar_records_and_progress_lines_never_garble(self):
        run_dir = os.path.join(self.tmp, "run")
        code, output = run_on_terminal(["evolve", CONFIG, "--run-dir", run_dir,
                                        "--local-workers", "2"])
        self.assertEqual(code, 0, output)
        self.assertRegex(output, r"  generation \d+ \[", "the live bar was drawn")
        self.assertRegex(output, r"\[info\] started 2 local worker", "records reached the terminal")
        visible = output.replace("\x1b[K", "").replace("\r", "\n")
        self.assertEqual(len(re.findall(r"^generation +\d+/3 ", visible, re.M)), 4)
        self.assertEqual(garbled_segments(output), [])
        with open(os.path.join(run_dir, "workers.log")) as f:
            workers = f.read()
        self.assertIn("[worker]", workers)
        self.assertIn("connected to", workers)
        self.assertNotIn("[worker]", output, "worker output stays off the terminal")
        with open(os.path.join(run_dir, "master.log")) as f:
            log = f.read()
        self.assertIn("started 2 local worker(s)", log)
        self.assertRegex(log, r"\[info\] generation +3/3 +best ")

    def test_quiet_prints_only_the_result(self):
        run_dir = os.path.join(self.tmp, "run")
        code, output = run_on_terminal(["evolve", CONFIG, "--run-dir", run_dir,
                                        "--local-workers", "1", "--quiet"])
        self.assertEqual(code, 0, output)
        lines = [l for l in output.replace("\x1b[K", "").replace("\r", "\n").split("\n")
                 if l.strip()]
        self.assertEqual(len(lines), 1, output)
        self.assertRegex(lines[0], FINISHED)
        with open(os.path.join(run_dir, "master.log")) as f:
            self.assertRegex(f.read(), r"\[info\] generation +3/3 +best ")

    def test_the_segment_check_catches_a_garbled_line(self):
        self.assertEqual(garbled_segments("  generation 1 [##..] 1/4, 2 worker(s)\r\x1b[K"
                                          "[12:00:00.000] [info] ok\n"), [])
        self.assertNotEqual(garbled_segments("  generation 1 [##..] 1/4, 2 worker(s)"
                                             "[12:00:00.000] [info] ok\n"), [])


if __name__ == "__main__":
    unittest.main()
