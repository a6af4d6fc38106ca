#!/usr/bin/python3
"""filmcomp used as a stranger would: `cmake --install` into a temporary prefix, the prefix moved
to another folder, the README's C++ example built against it with find_package(filmcomp) and with
pkg-config (outside the source tree), and run with the source tree and the build folder out of
reach (an empty folder over each, where root can make a private mount namespace; elsewhere the
consumer's build files are checked not to name them). The installed program and Python module
run from the moved prefix too, and the Python module's Defocus of a numpy array matches the C++
example's pixels bit for bit. Also: a parent project can add_subdirectory() the source tree."""

import os
import shutil
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import package_util as pkg  # noqa: E402


class InstalledPackage(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="filmcomp-package-")
        work = cls.tmp.name
        pkg.install(pkg.BUILD, os.path.join(work, "installed"))
        cls.prefix = pkg.relocate(os.path.join(work, "installed"), os.path.join(work, "moved", "prefix"))
        cls.work = work
        # The same example, built in the build tree: what every consumer must reproduce.
        cls.expected, _ = pkg.example_pixels(os.path.join(pkg.BUILD, "bin", "embed_example"), work, hidden=False)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_layout(self):
        for path in ["bin/filmcomp", "include/filmcomp/engine.h", "include/filmcomp/version.h",
                     "lib/cmake/filmcomp/filmcompConfig.cmake", "lib/cmake/filmcomp/filmcompConfigVersion.cmake",
                     "lib/pkgconfig/filmcomp.pc", "share/filmcomp/ocio/config.ocio"]:
            self.assertTrue(os.path.exists(os.path.join(self.prefix, path)), path)
        # Public headers only: each includes only filmcomp's public headers and standard ones.
        headers = os.path.join(self.prefix, "include", "filmcomp")
        for name in os.listdir(headers):
            with open(os.path.join(headers, name)) as f:
                for line in f:
                    if line.startswith("#include"):
                        included = line.split()[1]
                        self.assertTrue(included.startswith("<filmcomp/") or "/" not in included,
                                        f"{name}: {line.strip()}")

    def test_find_package_consumer(self):
        program, build = pkg.build_cmake_consumer(self.prefix, self.work)
        pixels, printed = pkg.example_pixels(program, self.work)
        self.assertIn("filmcomp 1.0.0", printed)
        self.assertEqual(pixels, self.expected, "the consumer's pixels differ from the build tree's")
        if not pkg.can_hide():
            self.assertEqual(pkg.mentions_build_or_source(build), [])

    def test_pkg_config_consumer(self):
        env = dict(os.environ, PKG_CONFIG_PATH=os.path.join(self.prefix, "lib", "pkgconfig"))
        flags = pkg.run(["pkg-config", "--cflags", "--libs", "--static", "filmcomp"], env=env).split()
        self.assertEqual(pkg.run(["pkg-config", "--modversion", "filmcomp"], env=env).strip(), "1.0.0")
        src = os.path.join(self.work, "pc-embed.cpp")
        with open(pkg.EXAMPLE) as f, open(src, "w") as out:
            out.write(f.read())
        program = os.path.join(self.work, "pc-embed")
        pkg.run(["g++", "-std=c++17", "-O2", src, "-o", program, *flags], cwd=self.work, hidden=True)
        self.assertNotIn(os.path.realpath(pkg.ROOT), " ".join(flags))
        pixels, _ = pkg.example_pixels(program, self.work)
        self.assertEqual(pixels, self.expected)

    def test_python_module_gives_the_cpp_pixels(self):
        modules = os.path.join(self.prefix, "lib", "python3", "dist-packages")
        raw = os.path.join(self.work, "python.raw")
        env = dict(os.environ, PYTHONPATH=modules)
        script = os.path.join(self.work, "same_graph.py")
        shutil.copy(os.path.join(pkg.ROOT, "tests", "package", "same_graph.py"), script)
        printed = pkg.run(["/usr/bin/python3", script, raw], cwd=self.work, env=env, hidden=True)
        self.assertIn(modules, printed, "the module imported is not the installed one")
        with open(raw, "rb") as f:
            self.assertEqual(f.read(), self.expected, "Python's Defocus of the array differs from C++'s")

    def test_version_agrees_with_the_config(self):
        printed = pkg.run([os.path.join(self.prefix, "bin", "filmcomp"), "--version"], hidden=True)
        with open(os.path.join(self.prefix, "lib", "cmake", "filmcomp", "filmcompConfigVersion.cmake")) as f:
            config = f.read()
        self.assertIn('set(PACKAGE_VERSION "1.0.0")', config)
        self.assertEqual(printed.strip(), "filmcomp 1.0.0")

    def test_a_newer_major_version_is_refused(self):
        src = os.path.join(self.work, "wants2")
        os.makedirs(src)
        with open(os.path.join(src, "CMakeLists.txt"), "w") as f:
            f.write("cmake_minimum_required(VERSION 3.21)\nproject(x LANGUAGES CXX)\nfind_package(filmcomp 2.0 REQUIRED)\n")
        result = subprocess.run(["cmake", "-S", src, "-B", os.path.join(src, "b"), f"-DCMAKE_PREFIX_PATH={self.prefix}"],
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("1.0.0", result.stdout)

    def test_installed_program_renders_from_the_moved_prefix(self):
        scene = os.path.join(self.work, "scene.yaml")
        with open(scene, "w") as f:
            f.write("filmcomp: 1\nnodes:\n"
                    "  - {id: plate, type: Checkerboard, size: [64, 48]}\n"
                    "  - {id: cs, type: ColorSpace, in: plate, to: ACEScg}\n"
                    "  - {id: out, type: Write, in: cs, file: out.exr}\n")
        pkg.run([os.path.join(self.prefix, "bin", "filmcomp"), "render", scene, "--quiet"], cwd=self.work, hidden=True)
        self.assertTrue(os.path.exists(os.path.join(self.work, "out.exr")))


def readme_block(section, language):
    """The first ```language block of README.md's `section`."""
    with open(os.path.join(pkg.ROOT, "README.md")) as f:
        text = f.read()
    start = text.index("\n## " + section + "\n")
    end = text.find("\n## ", start + 1)
    body = text[start:end if end >= 0 else len(text)]
    fence = "```" + language + "\n"
    return body[body.index(fence) + len(fence):].split("```", 1)[0]


class ReadmeExamples(unittest.TestCase):
    """The README shows the examples the tests build and run, as they are."""

    def test_cpp(self):
        with open(pkg.EXAMPLE) as f:
            self.assertEqual(readme_block("Using filmcomp from C++", "cpp"), f.read())

    def test_python(self):
        with open(os.path.join(pkg.ROOT, "examples", "embed", "embed.py")) as f:
            self.assertEqual(readme_block("Using filmcomp from Python", "python"), f.read())


class ParentProject(unittest.TestCase):
    def test_add_subdirectory(self):
        with tempfile.TemporaryDirectory(prefix="filmcomp-parent-") as work:
            build = os.path.join(work, "build")
            pkg.run(["cmake", "-S", os.path.join(pkg.ROOT, "tests", "package", "parent_project"), "-B", build, "-G",
                     "Ninja", f"-DFILMCOMP_SOURCE_DIR={pkg.ROOT}"])
            targets = pkg.run(["cmake", "--build", build, "--target", "help"])
            self.assertIn("embed", targets)
            self.assertIn("filmcomp_cli", targets)
            self.assertNotIn("filmcomp_tests", targets, "tests are built only when filmcomp is the top project")
            self.assertNotIn("bench_", targets)


if __name__ == "__main__":
    pkg.skip_sanitized_builds()
    unittest.main()
