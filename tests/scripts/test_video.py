#!/usr/bin/python3
"""`forage-sim replay --out FILE.mp4 / FILE.gif`: the recorded frames of a trial
through ffmpeg, one video frame per recorded frame, in the PNG renderer's look;
bad options are refused before any trial runs.

Needs FORAGE_BIN (the directory of forage-sim) and FORAGE_SOURCE; skipped,
saying so, where ffmpeg is not installed.
"""

import os
import shutil
import subprocess
import tempfile
import unittest

from PIL import Image, ImageChops

BIN = os.environ["FORAGE_BIN"]
SOURCE = os.environ["FORAGE_SOURCE"]
CONFIG = os.path.join(SOURCE, "tests/data/tiny_cpfa.textproto")  # 180 s at 16 ticks/s


def sim(*args):
    return subprocess.run([os.path.join(BIN, "forage-sim"), *args], capture_output=True,
                          text=True)


def probe(path):
    out = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                          "-show_entries", "stream=nb_read_frames,width,height,codec_name",
                          "-of", "default=noprint_wrappers=1", path],
                         capture_output=True, text=True, check=True).stdout
    return dict(line.split("=", 1) for line in out.split())


def frame(video, index, png):
    subprocess.run(["ffmpeg", "-v", "error", "-y", "-i", video, "-vf", f"select=eq(n\\,{index})",
                    "-vframes", "1", png], check=True)
    return Image.open(png).convert("RGB")


@unittest.skipUnless(shutil.which("ffmpeg") and shutil.which("ffprobe"),
                     "no ffmpeg: the video tests need Debian's ffmpeg "
                     "(scripts/install-deps installs it)")
class Videos(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="forage-video-")

    def tearDown(self):
        self.tmp.cleanup()

    def test_mp4_has_one_frame_per_recorded_frame_and_moves(self):
        path = os.path.join(self.tmp.name, "trial.mp4")
        made = sim("replay", CONFIG, "--out", path, "--fps", "10", "--speed", "20")
        self.assertEqual(made.returncode, 0, made.stderr)
        info = probe(path)
        self.assertEqual(info["codec_name"], "h264")
        # 2 s of the trial per frame (32 ticks), from 0 s to 180 s.
        self.assertEqual(int(info["nb_read_frames"]), 91)
        self.assertEqual(int(info["width"]) % 2, 0)
        first = frame(path, 0, os.path.join(self.tmp.name, "first.png"))
        last = frame(path, 90, os.path.join(self.tmp.name, "last.png"))
        diff = ImageChops.difference(first, last).convert("L")
        self.assertGreater(sum(1 for v in diff.getdata() if v > 40), 100)
        self.assertFalse(os.path.exists(path + ".tmp.mp4"))

    def test_gif(self):
        path = os.path.join(self.tmp.name, "trial.gif")
        made = sim("replay", CONFIG, "--out", path, "--fps", "5", "--speed", "30")
        self.assertEqual(made.returncode, 0, made.stderr)
        info = probe(path)
        self.assertEqual(info["codec_name"], "gif")
        self.assertEqual(int(info["nb_read_frames"]), 31)  # every 6 s from 0 s to 180 s

    def test_bad_options_are_refused_before_trials_run(self):
        for args, text in ((["--out", os.path.join(self.tmp.name, "t.avi")], "an .mp4 or .gif"),
                           (["--out", os.path.join(self.tmp.name, "t.mp4"), "--fps", "100",
                             "--speed", "1"], "shorter than one tick"),
                           (["--out", os.path.join(self.tmp.name, "no/dir/t.mp4")], "--out")):
            refused = sim("replay", CONFIG, *args)
            self.assertEqual(refused.returncode, 2, refused.stderr)
            self.assertIn(text, refused.stderr)
        self.assertEqual(os.listdir(self.tmp.name), [])


if __name__ == "__main__":
    unittest.main()
