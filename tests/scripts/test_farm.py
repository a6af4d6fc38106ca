#!/usr/bin/python3
"""`filmcomp farm` through a real Slurm: scripts/slurm_local.sh starts a one-node cluster in a
temporary folder, and every frame the farm renders must equal, bit for bit, the same frame
rendered locally.

A 6-frame sequence (in.####.exr, different pixels each frame) goes through Read -> film space ->
Defocus -> Write out.####.exr. The farm renders it in 3 tasks of 2 frames; a resubmission after
one output is deleted renders only that frame; an input frame that cannot be read fails its task,
and `submit --wait` names that task's log; a missing input frame fails `submit` itself. Needs root (slurmd) and Debian's Slurm packages
(scripts/install_deps.sh); uses the CLI in $FILMCOMP_CLI (set by ctest), else build/bin/filmcomp.
"""

import filecmp
import os
import re
import subprocess
import tempfile
import unittest

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("FILMCOMP_CLI") or os.path.join(ROOT, "build", "bin", "filmcomp")
SLURM_LOCAL = os.path.join(ROOT, "scripts", "slurm_local.sh")
FRAMES = range(1, 7)

SCENE = """filmcomp: 1
nodes:
  - {id: plate, type: Read, file: in.####.exr}
  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}
  - {id: blur, type: Defocus, in: film, size: 9, aperture: {blades: 6}}
  - {id: back, type: FromFilmSpace, in: blur}
  - {id: out, type: Write, in: back, file: out/out.####.exr}
"""


def write_plate(path, frame):
    """A small HDR plate that differs every frame: noise plus a few bright 'lights'."""
    rng = np.random.default_rng(frame)
    pixels = rng.random((48, 64, 3), dtype=np.float32) * 0.5
    for y, x in rng.integers(4, 44, size=(4, 2)):
        pixels[y, x] = 40.0
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(64, 48, 3, oiio.FLOAT))
    out.write_image(pixels)
    out.close()


def read_pixels(path):
    """Channel names and the pixels as raw 32-bit words (-0.0 and NaN bit patterns count too)."""
    image = oiio.ImageInput.open(path)
    try:
        spec = image.spec()
        return list(spec.channelnames), image.read_image(oiio.FLOAT).view(np.uint32)
    finally:
        image.close()


class FarmOnSlurm(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if os.geteuid() != 0:
            raise unittest.SkipTest("slurmd needs root")
        cls.tmp = tempfile.TemporaryDirectory(prefix="test_farm-")
        cls.dir = cls.tmp.name
        os.chmod(cls.dir, 0o755)  # munged runs as the munge user, and its socket is in there
        cls.env = dict(os.environ, FILMCOMP_SLURM_DIR=os.path.join(cls.dir, "slurm"))
        started = subprocess.run([SLURM_LOCAL, "start"], env=cls.env, stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True, timeout=90)
        if started.returncode != 0:
            cls.stop_slurm()
            raise AssertionError("slurm_local.sh start failed: " + started.stderr[-2000:])
        conf = re.search(r"^export SLURM_CONF=(.+)$", started.stdout, re.M)
        cls.env["SLURM_CONF"] = conf.group(1)

        cls.shot = os.path.join(cls.dir, "shot")
        os.makedirs(cls.shot)
        for f in FRAMES:
            write_plate(os.path.join(cls.shot, "in.%04d.exr" % f), f)
        cls.scene = os.path.join(cls.shot, "shot.yaml")
        with open(cls.scene, "w") as f:
            f.write(SCENE)
        cls.reference = os.path.join(cls.dir, "reference")
        local = cls.filmcomp("render", cls.scene, "--frames", "1-6", "--quiet",
                             "--set", "out.file=%s/out.####.exr" % cls.reference)
        if local.returncode != 0:
            cls.stop_slurm()
            raise AssertionError("local render failed: " + local.stderr[-2000:])

    @classmethod
    def tearDownClass(cls):
        cls.stop_slurm()
        cls.tmp.cleanup()

    @classmethod
    def stop_slurm(cls):
        subprocess.run([SLURM_LOCAL, "stop"], env=cls.env, timeout=90)
        status = subprocess.run([SLURM_LOCAL, "status"], env=cls.env, stdout=subprocess.PIPE, text=True, timeout=30)
        assert status.returncode != 0 and "running" not in status.stdout, "Slurm still runs: " + status.stdout

    @classmethod
    def filmcomp(cls, *args):
        return subprocess.run([CLI, *args], env=cls.env, cwd=cls.dir, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True, timeout=120)

    def output(self, frame):
        return os.path.join(self.shot, "out", "out.%04d.exr" % frame)

    def submit(self, *extra):
        """Submits frames 1-6 in tasks of 2 and waits; returns (the run, the job id, its logs by task)."""
        run = self.filmcomp("farm", "submit", self.scene, "--frames", "1-6", "--chunk", "2", "--wait", *extra)
        job = run.stdout.split("\n", 1)[0].strip()
        self.assertRegex(job, r"^\d+$", "submit prints the job id first: " + run.stdout + run.stderr)
        logs = {}
        for task in range(3):
            path = os.path.join(self.shot, "filmcomp-farm", "filmcomp-shot_%s_%d.log" % (job, task))
            with open(path) as f:
                logs[task] = f.read()
        return run, job, logs

    def assert_same_as_local(self, frame):
        """Byte for byte (filmcomp's files carry no write time); says whether the pixels differ too."""
        farm, local = self.output(frame), os.path.join(self.reference, "out.%04d.exr" % frame)
        self.assertTrue(os.path.exists(farm), "frame %d was not rendered by the farm" % frame)
        if filecmp.cmp(farm, local, shallow=False):
            return
        (farm_channels, farm_pixels), (local_channels, local_pixels) = read_pixels(farm), read_pixels(local)
        same = farm_channels == local_channels and np.array_equal(farm_pixels, local_pixels)
        self.fail("frame %d: the farm's file differs from the local one (%s)"
                  % (frame, "same pixels, other header" if same else "the pixels differ"))

    # The cases share one cluster and one shot folder, so they run in this order (names sort so).
    def test_1_every_frame_rendered_bit_identical(self):
        run, job, logs = self.submit()
        self.assertEqual(run.returncode, 0, run.stderr[-3000:])
        for f in FRAMES:
            self.assert_same_as_local(f)
        status = self.filmcomp("farm", "status", job)
        self.assertEqual(status.returncode, 0, status.stderr)
        for frames in ("1-2", "3-4", "5-6"):
            self.assertRegex(status.stdout, r"\n\d\s+%s\s+COMPLETED\s+/" % frames)

    def test_2_resubmission_renders_only_the_missing_frame(self):
        os.remove(self.output(3))
        untouched = {f: os.stat(self.output(f)).st_mtime_ns for f in FRAMES if f != 3}
        run, _, logs = self.submit()
        self.assertEqual(run.returncode, 0, run.stderr[-3000:])
        self.assert_same_as_local(3)
        for f, mtime in untouched.items():
            self.assertEqual(os.stat(self.output(f)).st_mtime_ns, mtime, "frame %d was rendered again" % f)
        for f in FRAMES:
            said = "frame %d done" % f if f == 3 else "frame %d skipped: its output exists" % f
            self.assertIn(said, logs[(f - 1) // 2])

    def test_3_failed_task_is_named_with_its_log(self):
        # A frame that is there when the shot is submitted but cannot be read when its task runs.
        with open(os.path.join(self.shot, "in.0005.exr"), "wb") as f:
            f.write(b"not an EXR")
        os.remove(self.output(5))
        run, job, logs = self.submit()
        self.assertEqual(run.returncode, 1, run.stdout + run.stderr)
        log = os.path.join(self.shot, "filmcomp-farm", "filmcomp-shot_%s_2.log" % job)
        errors = [line for line in run.stderr.splitlines() if line.startswith("filmcomp: error:")]
        self.assertEqual(len(errors), 1, "only task 2 failed: " + run.stderr)
        self.assertRegex(errors[0], r"task 2 \(frames 5-6\) FAILED \(exit status 1\): see " + re.escape(log) + "$")
        self.assertIn("in.0005.exr", logs[2])
        self.assertFalse(os.path.exists(self.output(5)))


class FarmWithoutSlurm(unittest.TestCase):
    def test_submit_says_slurm_is_missing_and_how_to_install_it(self):
        with tempfile.TemporaryDirectory(prefix="test_farm-") as folder:
            scene = os.path.join(folder, "shot.yaml")
            with open(scene, "w") as f:
                f.write("filmcomp: 1\nsettings: {frames: 1-2}\nnodes:\n"
                        "  - {id: c, type: Checkerboard}\n  - {id: out, type: Write, in: c, file: o.####.exr}\n")
            # A PATH with no Slurm on it: only what the CLI itself needs.
            run = subprocess.run([CLI, "farm", "submit", scene], env=dict(os.environ, PATH=folder),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
            self.assertEqual(run.returncode, 1, run.stderr)
            self.assertIn("Slurm is not installed", run.stderr)
            self.assertIn("apt-get install slurm-client", run.stderr)
            self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
            self.assertEqual(sorted(os.listdir(folder)), ["shot.yaml"], "nothing is written")

    def test_submit_checks_every_frame_before_submitting(self):
        with tempfile.TemporaryDirectory(prefix="test_farm-") as folder:
            write_plate(os.path.join(folder, "in.0001.exr"), 1)
            scene = os.path.join(folder, "shot.yaml")
            with open(scene, "w") as f:
                f.write(SCENE)
            run = subprocess.run([CLI, "farm", "submit", scene, "--frames", "1-2", "--chunk", "1"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
            self.assertEqual(run.returncode, 1, run.stderr)
            self.assertIn("frame 2 of '%s' is missing" % os.path.join(folder, "in.####.exr"), run.stderr)
            self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
            self.assertEqual(sorted(os.listdir(folder)), ["in.0001.exr", "shot.yaml"], "nothing is submitted")
            # Two frames, each of its own task, writing one file.
            write_plate(os.path.join(folder, "in.0002.exr"), 2)
            run = subprocess.run([CLI, "farm", "submit", scene, "--frames", "1-2", "--chunk", "1",
                                  "--set", "out.file=same.exr"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, timeout=60)
            self.assertEqual(run.returncode, 1, run.stderr)
            self.assertIn("frames 1 and 2 both write", run.stderr)
            self.assertNotIn("filmcomp-farm", os.listdir(folder), "nothing is submitted")


if __name__ == "__main__":
    unittest.main(verbosity=2)
