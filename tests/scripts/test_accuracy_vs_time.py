#!/usr/bin/python3
"""scripts/accuracy_vs_time.py --quick writes a well-formed CSV (and its PNG and Markdown).

Checks the form, not the numbers: the header, a row per (frame, diameter, quality) of the quick
subset, numbers that parse, finite where they must be, and the exact row's fixed values. Uses the
CLI in $FILMCOMP_CLI (set by ctest), else build/bin/filmcomp.
"""

import csv
import math
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "accuracy_vs_time.py")
CLI = os.environ.get("FILMCOMP_CLI") or os.path.join(ROOT, "build", "bin", "filmcomp")

REQUIRED = ["frame", "max_diameter", "quality", "seconds", "speedup_vs_exact", "psnr_db", "ssim", "bokeh_iou"]
QUICK_FRAMES = {"highlights"}
QUICK_DIAMETERS = {16, 32}
QUICK_QUALITIES = {"exact", "multires", "preview", "reference"}


def number(text):
    """A CSV number; 'inf' parses to infinity."""
    return float(text)


class QuickRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="test_accuracy_vs_time-")
        cls.out = cls.tmp.name
        proc = subprocess.run([sys.executable, SCRIPT, "--quick", "--out", cls.out, "--cli", CLI],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=300)
        cls.proc = proc
        cls.rows, cls.header, cls.widths = [], [], []
        path = os.path.join(cls.out, "accuracy_vs_time.csv")
        if proc.returncode == 0 and os.path.exists(path):
            with open(path, newline="") as f:
                lines = list(csv.reader(f))
            cls.header = lines[0] if lines else []
            cls.rows = [dict(zip(cls.header, r)) for r in lines[1:]]
            cls.widths = [len(r) for r in lines]

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_script_succeeds(self):
        self.assertEqual(self.proc.returncode, 0, self.proc.stderr[-3000:])

    def test_header(self):
        self.assertEqual(self.header[:len(REQUIRED)], REQUIRED)
        self.assertEqual(len(set(self.header)), len(self.header), "duplicate columns")
        self.assertEqual(set(self.widths), {len(self.header)}, "every line has as many fields as the header")

    def test_a_row_per_frame_diameter_quality(self):
        keys = [(r["frame"], int(r["max_diameter"]), r["quality"]) for r in self.rows]
        self.assertEqual(len(keys), len(set(keys)), "duplicate rows")
        expected = {(f, d, q) for f in QUICK_FRAMES for d in QUICK_DIAMETERS for q in QUICK_QUALITIES}
        self.assertEqual(set(keys), expected)

    def test_types_and_ranges(self):
        self.assertTrue(self.rows)
        for r in self.rows:
            where = "%s %s %s" % (r["frame"], r["max_diameter"], r["quality"])
            if r.get("note", "").startswith("skipped"):
                for k in REQUIRED[3:]:
                    self.assertEqual(r[k], "", where + " " + k)
                continue
            seconds = number(r["seconds"])
            self.assertTrue(math.isfinite(seconds) and seconds >= 0, where)
            speedup = number(r["speedup_vs_exact"])
            self.assertTrue(math.isfinite(speedup) and speedup > 0, where)
            psnr = number(r["psnr_db"])  # inf when identical to exact
            self.assertFalse(math.isnan(psnr), where)
            self.assertTrue(psnr > 0, where)
            ssim = number(r["ssim"])
            self.assertTrue(math.isfinite(ssim) and -1 <= ssim <= 1, where)
            iou = number(r["bokeh_iou"])
            self.assertTrue(math.isfinite(iou) and 0 <= iou <= 1, where)
            for k in ("wall_seconds", "process_cpu_seconds"):
                if k in r:
                    self.assertTrue(math.isfinite(number(r[k])) and number(r[k]) >= 0, where + " " + k)
            for k in ("threads", "runs"):
                if k in r:
                    self.assertGreaterEqual(int(r[k]), 1, where + " " + k)

    def test_exact_row_is_the_baseline(self):
        exact = [r for r in self.rows if r["quality"] == "exact"]
        self.assertEqual(len(exact), len(QUICK_FRAMES) * len(QUICK_DIAMETERS))
        for r in exact:
            self.assertEqual(number(r["psnr_db"]), math.inf)
            self.assertEqual(number(r["ssim"]), 1.0)
            self.assertEqual(number(r["bokeh_iou"]), 1.0)
            self.assertEqual(number(r["speedup_vs_exact"]), 1.0)

    def test_png_and_markdown(self):
        with open(os.path.join(self.out, "accuracy_vs_time.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        with open(os.path.join(self.out, "accuracy_vs_time.md")) as f:
            md = f.read()
        self.assertIn("| " + " | ".join(REQUIRED), md)
        self.assertIn("accuracy_vs_time.png", md)


if __name__ == "__main__":
    unittest.main()
