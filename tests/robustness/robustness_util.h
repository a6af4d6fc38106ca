#pragma once
// Shared by the red-team suites (tests/robustness/): a fixture folder the real command line runs
// in, and checks of what it printed and what it left behind. Every predicate returns an
// AssertionResult, so a test reads EXPECT_TRUE(cleanFailure(r, "cycle")) and a failure shows
// the whole output.
//
// Layout of a RobustFolder (all under one TempDir, which is what the snapshots cover, so a file
// escaping the scene folder through `..` is caught as damage too):
//   ROOT/                 root(): snapshotted before and after each run
//   ROOT/work/            dir(): the scene folder and the CLI's working directory
//   ROOT/work/plate.exr   16x16 RGB float EXR
//   ROOT/work/out.exr     a previous render's result (a copy of plate.exr) no failure may touch
//   ROOT/work/sub/        an empty folder
#include "tests/cli_harness.h"
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <stdlib.h>
#include <unistd.h>

// True in AddressSanitizer builds (the test binary is built with the CLI's flags): such builds
// need terabytes of virtual address space, so `ulimit -v` cases cannot run there.
#if defined(__SANITIZE_ADDRESS__)
#define FILMCOMP_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FILMCOMP_TEST_ASAN 1
#endif
#endif
#ifndef FILMCOMP_TEST_ASAN
#define FILMCOMP_TEST_ASAN 0
#endif

namespace filmcomp::testing::robustness {

namespace fs = std::filesystem;

constexpr bool kAsanBuild = FILMCOMP_TEST_ASAN != 0;

// The first line of the output (without its newline).
inline std::string firstLine(const std::string& out) { return out.substr(0, out.find('\n')); }

inline ::testing::AssertionResult describe(::testing::AssertionResult result, const CliResult& r) {
    return result << "\n--- exit status " << r.status << (r.signalled ? " (signalled)" : "")
                  << (r.timedOut ? " (timed out)" : "") << ", output:\n"
                  << r.out.substr(0, 4000) << (r.out.size() > 4000 ? "\n[... truncated]" : "") << "\n---";
}

// Neither crashed nor hung.
inline ::testing::AssertionResult survived(const CliResult& r) {
    if (r.timedOut) return describe(::testing::AssertionFailure() << "timed out (a hang)", r);
    if (r.signalled) return describe(::testing::AssertionFailure() << "killed by a signal (a crash)", r);
    return ::testing::AssertionSuccess();
}

// The error-line contract: exactly one line on stdout + stderr, starting "filmcomp: error: ",
// plain text (no control characters but its final newline), containing every `substrings`.
inline ::testing::AssertionResult cleanErrorLine(const CliResult& r, const std::vector<std::string>& substrings) {
    const std::string prefix = "filmcomp: error: ";
    if (r.out.rfind(prefix, 0) != 0)
        return describe(::testing::AssertionFailure() << "the output does not start with '" << prefix << "'", r);
    const auto lines = std::count(r.out.begin(), r.out.end(), '\n');
    if (lines != 1 || r.out.back() != '\n')
        return describe(::testing::AssertionFailure() << "expected exactly one line, got " << lines << " newline(s)", r);
    const auto controls = std::count_if(r.out.begin(), r.out.end() - 1,
                                        [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; });
    if (controls) return describe(::testing::AssertionFailure() << controls << " control character(s) in the line", r);
    for (const std::string& s : substrings)
        if (r.out.find(s) == std::string::npos)
            return describe(::testing::AssertionFailure() << "the error line does not contain '" << s << "'", r);
    return ::testing::AssertionSuccess();
}

// A clean failure: no crash, no hang, exit `status`, one clean error line containing `substrings`.
inline ::testing::AssertionResult cleanFailure(const CliResult& r, const std::vector<std::string>& substrings,
                                               int status = 1) {
    if (auto s = survived(r); !s) return s;
    if (r.status != status)
        return describe(::testing::AssertionFailure() << "expected exit status " << status, r);
    return cleanErrorLine(r, substrings);
}
// (A brace list of strings picks this overload, not std::string's iterator-pair constructor.)
inline ::testing::AssertionResult cleanFailure(const CliResult& r, std::initializer_list<std::string> substrings,
                                               int status = 1) {
    return cleanFailure(r, std::vector<std::string>(substrings), status);
}
inline ::testing::AssertionResult cleanFailure(const CliResult& r, const std::string& substring, int status = 1) {
    return cleanFailure(r, std::vector<std::string>{substring}, status);
}
inline ::testing::AssertionResult cleanFailure(const CliResult& r, const char* substring, int status = 1) {
    return cleanFailure(r, std::vector<std::string>{substring}, status);
}

// Success: no crash, no hang, exit 0, and no error line.
inline ::testing::AssertionResult succeeded(const CliResult& r) {
    if (auto s = survived(r); !s) return s;
    if (r.status != 0) return describe(::testing::AssertionFailure() << "expected exit status 0", r);
    if (r.out.find("filmcomp: error:") != std::string::npos)
        return describe(::testing::AssertionFailure() << "exit 0 but an error line was printed", r);
    return ::testing::AssertionSuccess();
}

// For hostile input where either outcome is acceptable: success, or exit 1 with a clean error
// line (containing `substrings` when given).
inline ::testing::AssertionResult succeededOrCleanFailure(const CliResult& r,
                                                          const std::vector<std::string>& substrings = {}) {
    if (auto s = survived(r); !s) return s;
    if (r.status == 0) return succeeded(r);
    return cleanFailure(r, substrings, 1);
}

// The error line starts with `prefix` right after "filmcomp: error: ".
inline ::testing::AssertionResult errorStartsWith(const CliResult& r, const std::string& prefix) {
    const std::string full = "filmcomp: error: " + prefix;
    if (r.out.rfind(full, 0) == 0) return ::testing::AssertionSuccess();
    return describe(::testing::AssertionFailure() << "the error line does not start with '" << full << "'", r);
}

// The error names the scene position FILE:LINE:COLUMN (followed by ": ").
inline ::testing::AssertionResult errorAt(const CliResult& r, const std::string& file, int line, int column) {
    const std::string at = file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
    if (r.out.find(at) != std::string::npos) return ::testing::AssertionSuccess();
    return describe(::testing::AssertionFailure() << "the error line does not name '" << at << "'", r);
}

// Nothing removed, changed or left behind; `allowed` lists entries that may differ (e.g. an
// output that was meant to be written), by their path relative to the snapshot root; an allowed
// folder covers everything under it.
inline ::testing::AssertionResult untouched(const std::vector<std::string>& damage,
                                            const std::vector<std::string>& allowed = {}) {
    std::vector<std::string> real;
    for (const std::string& d : damage) {
        const bool ok = std::any_of(allowed.begin(), allowed.end(), [&](const std::string& a) {
            return d.rfind(a + " was ", 0) == 0 || d.rfind(a + "/", 0) == 0;
        });
        if (!ok) real.push_back(d);
    }
    if (real.empty()) return ::testing::AssertionSuccess();
    auto failure = ::testing::AssertionFailure() << "the folder was damaged:";
    for (const std::string& d : real) failure << "\n  " << d;
    return failure;
}

// A shell prefix that runs the CLI without root's privilege, for the cases where permission bits
// must stop it: "" when the tests do not run as root, else setpriv as nobody. nullopt when nobody
// cannot run this build (no setpriv, or the checkout sits in a folder other users cannot enter,
// such as a private mktemp folder): those cases then cannot be run and say so.
inline std::optional<std::string> unprivilegedPrefix() {
    if (::geteuid() != 0) return std::string();
    const std::string prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups env";
    // The shipped config, found beside the program as the CLI finds it.
    const std::string config = (fs::path(FILMCOMP_CLI).parent_path() / "../share/filmcomp/ocio/config.ocio").string();
    const std::string probe = prefix + " sh -c " + shellQuote("test -x " + shellQuote(FILMCOMP_CLI) + " && test -r " +
                                                              shellQuote(config)) + " >/dev/null 2>&1";
    if (std::system(probe.c_str()) != 0) return std::nullopt;
    return prefix;
}

// Whether `text` is valid JSON (for --stats files), by Python's parser with NaN and Infinity
// refused: Debian's python3 is already what the project's scripts run on.
inline bool isValidJson(const std::string& text) {
    TempDir dir;
    const fs::path file = dir.path() / "check.json";
    writeBytes(file, text);
    const std::string cmd = "/usr/bin/python3 -c 'import json, sys; json.load(open(sys.argv[1], encoding=\"utf-8\"), parse_constant=lambda c: sys.exit(1))' " +
                            shellQuote(file.string()) + " 2>/dev/null";
    return std::system(cmd.c_str()) == 0;
}

// `ulimit -v` in normal builds, to keep a runaway allocation (a bug under test) from taking the
// machine's memory; nothing under AddressSanitizer, which cannot run under it (AsanMemoryCap).
inline std::string memoryCapPrefix(long megabytes) {
    if (kAsanBuild) return "";
    return "ulimit -v " + std::to_string(megabytes * 1024) + " &&";
}

// Under AddressSanitizer, the same cap through ASAN_OPTIONS of the commands runCli starts while
// it lives (a single allocation over the cap fails as std::bad_alloc, a resident size over it
// ends the process). Nothing in normal builds.
class AsanMemoryCap {
public:
    explicit AsanMemoryCap(long megabytes) {
        if (!kAsanBuild) return;
        const char* old = std::getenv("ASAN_OPTIONS");
        had_ = old != nullptr;
        if (old) old_ = old;
        const std::string mb = std::to_string(megabytes);
        ::setenv("ASAN_OPTIONS", (old_ + ":max_allocation_size_mb=" + mb + ":hard_rss_limit_mb=" + mb).c_str(), 1);
    }
    ~AsanMemoryCap() {
        if (!kAsanBuild) return;
        if (had_) ::setenv("ASAN_OPTIONS", old_.c_str(), 1);
        else ::unsetenv("ASAN_OPTIONS");
    }
    AsanMemoryCap(const AsanMemoryCap&) = delete;
    AsanMemoryCap& operator=(const AsanMemoryCap&) = delete;

private:
    bool had_ = false;
    std::string old_;
};

constexpr long kDefaultMemoryCapMb = 4096;

// The 16x16 RGB plate every RobustFolder holds (made once per process, then copied).
inline const std::string& plateExrBytes() {
    static const std::string bytes = [] {
        TempDir tmp;
        writeExr(tmp.file("plate.exr"), 16, 16, {"R", "G", "B"},
                 [](int x, int y, int c) { return 0.1f * float((x + y + c) % 7); });
        return readBytes(tmp.path() / "plate.exr");
    }();
    return bytes;
}

// A fresh fixture folder (see the layout above). run() snapshots ROOT before and after the
// command; damage() is what that run changed.
class RobustFolder {
public:
    RobustFolder() {
        fs::create_directories(dir());
        fs::create_directories(dir() / "sub");
        writeBytes(dir() / "plate.exr", plateExrBytes());
        writeBytes(dir() / "out.exr", plateExrBytes());
    }

    const fs::path& root() const { return tmp_.path(); }
    fs::path dir() const { return tmp_.path() / "work"; }
    fs::path path(const std::string& relative) const { return dir() / relative; }

    // Writes a file (by default the scene, scene.yaml) in the scene folder.
    void write(const std::string& relative, const std::string& bytes) const {
        const fs::path p = path(relative);
        if (p.has_parent_path()) fs::create_directories(p.parent_path());
        writeBytes(p, bytes);
    }
    void scene(const std::string& text, const std::string& name = "scene.yaml") const { write(name, text); }

    // Runs `filmcomp ARGS` in the scene folder (or `cwd`), recording what changed under ROOT.
    // The CLI runs under a memory cap (kDefaultMemoryCapMb), so a bug that allocates without
    // bound fails its test instead of taking the shared machine's memory; `prefix` may lower it.
    CliResult run(const std::string& args, int timeoutSeconds = 30, const std::string& prefix = "",
                  const fs::path& cwd = {}) {
        const auto before = snapshot(root());
        CliResult r;
        {
            const AsanMemoryCap cap(kDefaultMemoryCapMb);
            r = runCli(cwd.empty() ? dir() : cwd, args, timeoutSeconds,
                       memoryCapPrefix(kDefaultMemoryCapMb) + " " + prefix);
        }
        damage_ = filmcomp::testing::damage(before, snapshot(root()));
        return r;
    }
    const std::vector<std::string>& damage() const { return damage_; }

    // What this run may leave: nothing (a failure) or only the given entries (relative to ROOT,
    // e.g. "work/out.exr").
    ::testing::AssertionResult untouched(const std::vector<std::string>& allowed = {}) const {
        return robustness::untouched(damage_, allowed);
    }

    // untouched(allowed) after a success, untouched() after a failure.
    ::testing::AssertionResult untouchedUnlessSucceeded(const CliResult& r,
                                                        const std::vector<std::string>& allowed = {"work/out.exr"}) const {
        return r.status == 0 ? untouched(allowed) : untouched();
    }

private:
    TempDir tmp_;
    std::vector<std::string> damage_;
};

// The 1-based line and column where `needle` first occurs in `text` (0, 0 when absent), so a
// test states positions by pointing at text rather than counting columns.
struct TextPosition {
    int line = 0, column = 0;
};
inline TextPosition positionOf(const std::string& text, const std::string& needle, size_t from = 0) {
    const size_t at = text.find(needle, from);
    if (at == std::string::npos) return {};
    const size_t lineStart = text.rfind('\n', at == 0 ? 0 : at - 1);
    const int line = 1 + int(std::count(text.begin(), text.begin() + long(at), '\n'));
    const int column = int(at - (lineStart == std::string::npos || at == 0 ? 0 : lineStart + 1)) + 1;
    return {line, column};
}
inline ::testing::AssertionResult errorAt(const CliResult& r, const std::string& file, TextPosition p) {
    return errorAt(r, file, p.line, p.column);
}

// Scene text helpers.
inline std::string sceneHeader() { return "filmcomp: 1\nnodes:\n"; }

// A small valid scene: a 4x4 Constant written to out.exr, with `extra` lines appended to the
// node list (each "  - {...}\n").
inline std::string constantScene(const std::string& extra = "") {
    return sceneHeader() + "  - {id: c, type: Constant, size: [4, 4], color: [0.5, 0.25, 0.125, 1]}\n" + extra +
           "  - {id: out, type: Write, in: c, file: out.exr}\n";
}

}  // namespace filmcomp::testing::robustness
