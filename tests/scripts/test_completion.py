#!/usr/bin/python3
"""scripts/filmcomp-completion.bash, sourced in a bash without any startup files, completes
commands, a command's own options, option choices, scene files and node types, all read from the
program's usage (so this also checks that usage keeps the layout the script reads). Every
completion runs in one bash, so each usage is asked of the program once. Uses the CLI in
$FILMCOMP_CLI (set by ctest), else build/bin/filmcomp.
"""

import os
import shlex
import subprocess
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("FILMCOMP_CLI") or os.path.join(ROOT, "build", "bin", "filmcomp")
SCRIPT = os.path.join(ROOT, "scripts", "filmcomp-completion.bash")

# (the words after the program, the last one being completed) -> what the script offers
CASES = [
    ["va"],
    [""],
    ["render", "--pro"],
    ["render", "shot.yaml", "--progress", ""],
    ["validate", "--missing-frames", ""],
    ["validate", "--"],
    ["render", "sh"],
    ["render", "shot.yaml", "--stats", "sh"],
    ["nodes", "Def"],
    ["nodes", "Defocus", "W"],
    ["farm", ""],
    ["farm", "submit", "--ch"],
    ["help", "farm", ""],
]


def complete_all(cases, cwd):
    """What the script offers for each case, as a set of words."""
    lines = ["source " + shlex.quote(SCRIPT)]
    for words in cases:
        line = " ".join(shlex.quote(w) for w in [CLI] + words)
        lines.append("COMP_WORDS=(%s); COMP_CWORD=%d; _filmcomp %s %s %s" % (
            line, len(words), shlex.quote(CLI), shlex.quote(words[-1]),
            shlex.quote(([CLI] + words)[-2])))
        lines.append('printf "%s\\n" "${COMPREPLY[*]}"')
    done = subprocess.run(["bash", "--norc", "--noprofile", "-c", "\n".join(lines)], cwd=cwd,
                          stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=120)
    if done.returncode != 0:
        raise AssertionError("bash failed: " + done.stderr)
    offered = done.stdout.split("\n")[:len(cases)]
    return {tuple(words): set(line.split()) for words, line in zip(cases, offered)}


class Completion(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="test_completion-")
        for name in ["shot.yaml", "shot.txt"]:
            open(os.path.join(cls.tmp.name, name), "w").close()
        os.mkdir(os.path.join(cls.tmp.name, "shots"))
        cls.offered = complete_all(CASES, cls.tmp.name)

    def offers(self, *words):
        return self.offered[tuple(words)]

    def test_commands(self):
        self.assertEqual(self.offers("va"), {"validate"})
        self.assertTrue({"render", "validate", "graph", "nodes", "farm", "help", "version",
                         "--help", "--version"} <= self.offers(""))
        self.assertEqual(self.offers("farm", ""), {"submit", "status", "--help"})
        self.assertEqual(self.offers("help", "farm", ""), {"submit", "status"})

    def test_each_command_has_its_own_options(self):
        self.assertEqual(self.offers("render", "--pro"), {"--progress"})
        self.assertEqual(self.offers("farm", "submit", "--ch"), {"--chunk"})
        validate = self.offers("validate", "--")
        self.assertTrue({"--frames", "--set", "--var", "--missing-frames", "--help"} <= validate)
        self.assertFalse({"--threads", "--progress", "--stats"} & validate)

    def test_choices_of_an_option(self):
        self.assertEqual(self.offers("render", "shot.yaml", "--progress", ""), {"bar", "lines", "none"})
        self.assertEqual(self.offers("validate", "--missing-frames", ""), {"error", "black", "hold"})

    def test_files(self):
        # A scene is a YAML file (or a folder on the way to one); --stats takes any file.
        self.assertEqual(self.offers("render", "sh"), {"shot.yaml", "shots"})
        self.assertEqual(self.offers("render", "shot.yaml", "--stats", "sh"), {"shot.yaml", "shot.txt", "shots"})

    def test_node_types(self):
        self.assertEqual(self.offers("nodes", "Def"), {"Defocus"})
        self.assertEqual(self.offers("nodes", "Defocus", "W"), {"Write"})


if __name__ == "__main__":
    unittest.main()
