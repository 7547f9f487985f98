"""Every forage binary and subcommand answers --help with exit 0, names each of its flags
and shows each option's default; a mistyped command or flag gets a suggestion and exit 2.

  FORAGE_BIN=build/bin python3 -m unittest test_cli_help
"""
import os
import re
import subprocess
import unittest

BIN = os.environ.get("FORAGE_BIN", "build/bin")
COMMANDS = {"forage-master": ["evolve", "resume", "status", "export"],
            "forage-sim": ["run", "bench"],
            "forage-worker": [None]}


def run(*args):
    return subprocess.run([os.path.join(BIN, args[0]), *args[1:]], capture_output=True,
                          text=True, timeout=60)


def completion_flags(tool):
    """{command or None: [flags]} from the generated bash completion."""
    script = run(tool, "--bash-completion").stdout
    flags = {}
    for name, words in re.findall(r'^\s+(\S+)\) words="([^"]*)"', script, re.M):
        flags[None if name == "*" else name] = [w for w in words.split() if w.startswith("--")]
    return flags


class HelpTest(unittest.TestCase):
    def test_every_command_answers_help_naming_every_flag_with_its_default(self):
        for tool, commands in COMMANDS.items():
            flags = completion_flags(tool)
            for command in commands:
                for help_flag in ("--help", "-h"):
                    args = [tool] + ([command] if command else []) + [help_flag]
                    with self.subTest(args=args):
                        done = run(*args)
                        self.assertEqual(done.returncode, 0, done.stderr)
                        self.assertIn("Usage:", done.stdout)
                        for flag in flags[command] if command else flags[None]:
                            if flag == "--bash-completion":
                                continue  # hidden on purpose
                            self.assertRegex(done.stdout, re.escape(flag) + r"\b")
                        # An option that takes a value shows its default (or is required).
                        for line in done.stdout.splitlines():
                            m = re.match(r"^\s+(--[a-z-]+) (TEXT|INT|UINT|FLOAT)", line)
                            if m:
                                self.assertTrue("=" in line or "REQUIRED" in line,
                                                f"{args}: no default shown for {m.group(1)}")

    def test_version_and_help_all(self):
        for tool in COMMANDS:
            with self.subTest(tool=tool):
                self.assertEqual(run(tool, "--version").returncode, 0)
                self.assertRegex(run(tool, "--version").stdout, rf"^{tool} \S+")
                self.assertEqual(run(tool, "--help-all").returncode, 0)

    def test_a_mistyped_command_or_flag_gets_a_suggestion_and_exit_2(self):
        cases = [
            (["forage-master", "evolv", "x"], "unknown command 'evolv' (did you mean 'evolve'?)"),
            (["forage-master", "evolve", "x", "--run-dir", "d", "--local-worker", "2"],
             "unknown flag --local-worker (did you mean --local-workers?)"),
            (["forage-sim", "bnech", "x"], "did you mean 'bench'?"),
            (["forage-worker", "--conect", "tcp://127.0.0.1:1"], "did you mean --connect?"),
            (["forage-master", "frobnicate"], "unknown command 'frobnicate'"),
        ]
        for args, message in cases:
            with self.subTest(args=args):
                done = run(*args)
                self.assertEqual(done.returncode, 2)
                self.assertIn(message, done.stderr)
                self.assertEqual(done.stdout, "")


if __name__ == "__main__":
    unittest.main()
