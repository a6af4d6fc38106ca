#!/usr/bin/python3
"""The shared library (-DBUILD_SHARED_LIBS=ON) as a stranger gets it: built from the sources in a
temporary folder, installed, the prefix moved elsewhere. libfilmcomp.so exports the public API
only (include/filmcomp/, FILMCOMP_API), never the nodes or kernels; the README's C++ example built
against it with find_package gives the static build's pixels bit for bit; the installed program
finds the library beside it ($ORIGIN/../lib) wherever the prefix is."""

import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import package_util as pkg  # noqa: E402


class SharedLibrary(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="filmcomp-shared-")
        work = cls.work = cls.tmp.name
        build = os.path.join(work, "build")
        pkg.run(["cmake", "-S", pkg.ROOT, "-B", build, "-G", "Ninja", "-DBUILD_SHARED_LIBS=ON",
                 "-DFILMCOMP_BUILD_TESTS=OFF", "-DFILMCOMP_BUILD_BENCHMARKS=OFF", "-DFILMCOMP_BUILD_PYTHON=OFF"])
        pkg.run(["cmake", "--build", build, "--target", "filmcomp", "filmcomp_cli"])
        pkg.install(build, os.path.join(work, "installed"))
        cls.prefix = pkg.relocate(os.path.join(work, "installed"), os.path.join(work, "moved", "prefix"))
        cls.library = os.path.join(cls.prefix, "lib", "libfilmcomp.so")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_exports_the_public_api_only(self):
        symbols = pkg.run(["nm", "-DC", "--defined-only", self.library]).splitlines()
        self.assertGreater(len(symbols), 50)
        for line in symbols:
            kind, name = line.split(" ", 2)[1:]
            self.assertNotRegex(name, r"filmcomp::(nodes|kernels|cli)::", line)
            # Strong symbols are filmcomp's own; the rest are weak template instances (std::vector
            # of a public type, say) that every program using those types has too.
            if kind in "TDBR":
                self.assertTrue(name.startswith(("filmcomp::", "typeinfo for filmcomp::", "vtable for filmcomp::",
                                                 "typeinfo name for filmcomp::", "VTT for filmcomp::")), line)
        names = "\n".join(symbols)
        for api in ["filmcomp::Engine::render", "filmcomp::loadScene", "filmcomp::version()",
                    "filmcomp::Graph::withImage", "typeinfo for filmcomp::Error"]:
            self.assertIn(api, names)

    def test_consumer_gives_the_static_builds_pixels(self):
        program, _ = pkg.build_cmake_consumer(self.prefix, self.work)
        self.assertIn(self.prefix, pkg.run(["ldd", program]), "the consumer does not use the installed library")
        pixels, printed = pkg.example_pixels(program, self.work)
        static, _ = pkg.example_pixels(os.path.join(pkg.BUILD, "bin", "embed_example"), self.work, hidden=False)
        self.assertIn("filmcomp 1.0.0", printed)
        self.assertEqual(pixels, static)

    def test_installed_program_finds_the_library_beside_it(self):
        program = os.path.join(self.prefix, "bin", "filmcomp")
        linked = [line for line in pkg.run(["ldd", program]).splitlines() if "libfilmcomp" in line]
        self.assertEqual(len(linked), 1)
        self.assertIn(os.path.join(self.prefix, "bin", "..", "lib"), linked[0])
        self.assertEqual(pkg.run([program, "--version"], hidden=True).strip(), "filmcomp 1.0.0")
        result = subprocess.run([program, "nodes"], stdout=subprocess.PIPE, text=True)
        self.assertIn("Defocus", result.stdout)


if __name__ == "__main__":
    pkg.skip_sanitized_builds()
    unittest.main()
