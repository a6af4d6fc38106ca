"""What the package tests share: installing a build into a prefix, moving the prefix where the
build knows nothing of, building the README's C++ example against it as a stranger would (outside
the source tree), and running programs with the source tree and build folder out of reach."""

import os
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.environ.get("FILMCOMP_BUILD_DIR") or os.path.join(ROOT, "build")
EXAMPLE = os.path.join(ROOT, "examples", "embed", "embed.cpp")
SKIP = 77  # ctest's SKIP_RETURN_CODE for script tests


def cache_value(build, name):
    with open(os.path.join(build, "CMakeCache.txt")) as cache:
        for line in cache:
            if line.startswith(name + ":"):
                return line.split("=", 1)[1].strip()
    return ""


def skip_sanitized_builds():
    """A sanitized library needs the sanitizer's flags in every program linking it, which a
    stranger's project does not have: the package is checked in the plain build."""
    kind = cache_value(BUILD, "FILMCOMP_SANITIZE")
    if kind:
        print(f"skipped: {BUILD} is a {kind}-sanitized build; the package is checked in the plain build")
        sys.exit(SKIP)


def run(cmd, cwd=None, env=None, hidden=False):
    """Runs cmd and returns its stdout; fails with its output when it exits non-zero. `hidden`:
    with the source tree and the build folder made empty folders for the command (a private
    mount namespace, where the user may make one), so it cannot read anything from them."""
    env = dict(env if env is not None else os.environ)
    env.pop("OCIO", None)
    if hidden and can_hide():
        hide = " && ".join(f'mount -t tmpfs filmcomp-hidden "{d}"' for d in hidden_dirs())
        cmd = ["unshare", "--mount", "--propagation", "private", "sh", "-c", hide + ' && exec "$@"', "sh"] + cmd
    result = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if result.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} exited {result.returncode}:\n{result.stdout}")
    return result.stdout


def hidden_dirs():
    dirs = [ROOT]
    if not os.path.realpath(BUILD).startswith(os.path.realpath(ROOT) + os.sep):
        dirs.append(BUILD)
    return dirs


def can_hide():
    return os.geteuid() == 0 and shutil.which("unshare") is not None


def install(build, prefix):
    run(["cmake", "--install", build, "--prefix", prefix])


def relocate(prefix, elsewhere):
    """The prefix moved to another folder: nothing may remember where it was installed."""
    shutil.copytree(prefix, elsewhere, symlinks=True)
    shutil.rmtree(prefix)
    return elsewhere


def mentions_build_or_source(path):
    """Files under `path` (a consumer's build folder) that name the source tree or build folder."""
    names = [os.path.realpath(ROOT), os.path.realpath(BUILD)]
    found = []
    for folder, _, files in os.walk(path):
        for name in files:
            if name.endswith((".txt", ".json", ".make", ".cmake", ".ninja", ".rsp")):
                with open(os.path.join(folder, name), errors="replace") as f:
                    text = f.read()
                if any(n in text for n in names):
                    found.append(os.path.join(folder, name))
    return found


def build_cmake_consumer(prefix, work, extra_args=()):
    """The README's C++ example as someone else's CMake project using find_package(filmcomp)."""
    src = os.path.join(work, "consumer-src")
    build = os.path.join(work, "consumer-build")
    shutil.copytree(os.path.join(ROOT, "tests", "package", "cmake_consumer"), src)
    shutil.copy(EXAMPLE, src)
    run(["cmake", "-S", src, "-B", build, "-G", "Ninja", f"-DCMAKE_PREFIX_PATH={prefix}",
         "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON", *extra_args], hidden=True)
    run(["cmake", "--build", build], hidden=True)
    return os.path.join(build, "embed"), build


def example_pixels(program, work, hidden=True):
    """Runs the example program; its pixels as raw float32 bytes, and what it printed."""
    raw = os.path.join(work, os.path.basename(program) + "-" + str(len(os.listdir(work))) + ".raw")
    printed = run([program, raw], cwd=work, hidden=hidden)
    with open(raw, "rb") as f:
        return f.read(), printed
