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
                            m = re.match(r"^\s+(--[a-z-]+) (VALUE|N|X|ENDPOINT|\{)", line)
                            if m:
                                self.assertTrue("=" in line or "REQUIRED" in line,
                                                f"{args}: no default shown for {m.group(1)}")

    def test_help_shows_no_type_tags(self):
        # CLI11's own tags ("INT:UINT:INT in [1 - 100000]") are replaced by a placeholder
        # and the range.
        for tool, commands in COMMANDS.items():
            for command in commands:
                out = run(tool, *([command] if command else []), "--help").stdout
                with self.subTest(tool=tool, command=command):
                    self.assertNotRegex(out, r"\b(TEXT|INT|UINT|FLOAT)\b")
        out = run("forage-sim", "run", "--help").stdout
        self.assertIn("--trials N=the config's trials (8) (1..100000)", out)

    def test_man_pages_have_their_sections(self):
        for tool in COMMANDS:
            page = run(tool, "--man-page").stdout
            with self.subTest(tool=tool):
                self.assertIn(".SH NAME\n" + tool.replace("-", "\\-") + " \\- ", page)
                self.assertNotIn("manual page for", page)
                for section in ("SYNOPSIS", "DESCRIPTION", "OPTIONS", "EXAMPLES", "EXIT STATUS",
                                "SEE ALSO"):
                    self.assertIn(".SH " + section, page)
        master = run("forage-master", "--man-page").stdout
        for text in (".SH FILES", ".SH ENVIRONMENT", "FORAGE_WORKER", ".SS \"forage\-master evolve"):
            self.assertIn(text, master)

    def test_completion_offers_option_values(self):
        script = run("forage-master", "--bash-completion").stdout
        def complete(*words):
            words = list(words)
            out = subprocess.run(
                ["bash", "-c", script + "\nCOMP_WORDS=(" + " ".join(f"'{w}'" for w in words) +
                 f"); COMP_CWORD={len(words) - 1}; _forage_master; echo \"${{COMPREPLY[*]}}\""],
                capture_output=True, text=True, check=True).stdout.split()
            return out
        self.assertEqual(complete("forage-master", "export", "RUN", "--format", "ar"),
                         ["argos", "argos-experiment"])
        self.assertEqual(complete("forage-master", "export", "RUN", "--argos-element", ""),
                         ["CPFA", "MPFA"])
        self.assertIn("model.profile=", complete("forage-master", "evolve", "C", "--set", "model.pro"))
        # bash splits --set model.profile=CPFA at '=': the value after it is completed too.
        self.assertEqual(complete("forage-master", "evolve", "C", "--set", "model.profile", "=",
                                  "CPFA"), ["CPFA_ARGOS"])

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
