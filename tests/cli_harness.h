#pragma once
// Runs the real command line the way a user or a farm does, and proves what it leaves behind:
// shared by the bad-scene corpus and the red-team suite (tests/robustness/).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace filmcomp::testing {

struct CliResult {
    int status = -1;         // exit status, or 128 + signal
    bool signalled = false;  // killed by a signal (a crash), including a time-out's kill
    bool timedOut = false;   // still running after the time limit: a hang
    std::string out;         // stdout and stderr together
};

inline std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// One run of the command line: `program ARGS` (ARGS as shell words) in `cwd` with no standard
// input. `prefix` is shell text run first in the same shell (e.g. "ulimit -n 64 &&", "env -u OCIO").
struct CliJob {
    std::filesystem::path cwd;
    std::string args;
    std::string prefix;
    std::string program = FILMCOMP_CLI;  // the build's CLI, or a copy of it elsewhere
};

// The job as one shell command, killed after `timeoutSeconds`. Under AddressSanitizer an
// impossible allocation must throw std::bad_alloc like it does in a normal build, not abort.
inline std::string cliCommand(const CliJob& job, int timeoutSeconds) {
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string env =
        "ASAN_OPTIONS=" + shellQuote(std::string(asan ? asan : "") + ":allocator_may_return_null=1");
    return "cd " + shellQuote(job.cwd.string()) + " && ulimit -c 0 && " + job.prefix + " " + env +
           " timeout -k 5 " + std::to_string(timeoutSeconds) + " " + shellQuote(job.program) + " " + job.args +
           " </dev/null 2>&1";
}

inline CliResult finishCli(FILE* pipe) {
    CliResult r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
    const int status = pclose(pipe);
    r.signalled = WIFSIGNALED(status);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    // timeout(1) exits 124 when it had to stop the command, 137 when it had to kill it.
    r.timedOut = r.status == 124 || r.status == 137;
    // The shell reports a child killed by a signal as 128 + signal.
    if (r.status > 128) r.signalled = true;
    return r;
}

// Runs every job at once and returns their results in order: each start of the CLI costs a few
// tenths of a second (it loads some 260 shared libraries), so independent runs overlap. Their
// outputs are a few lines, far less than a pipe holds, so collecting them one after the other
// cannot stall the others.
inline std::vector<CliResult> runConcurrently(const std::vector<CliJob>& jobs, int timeoutSeconds = 120) {
    std::vector<FILE*> pipes;
    for (const CliJob& job : jobs) {
        FILE* pipe = popen(cliCommand(job, timeoutSeconds).c_str(), "r");
        if (!pipe) throw std::runtime_error("cannot start " + job.program);
        pipes.push_back(pipe);
    }
    std::vector<CliResult> results;
    for (FILE* pipe : pipes) results.push_back(finishCli(pipe));
    return results;
}

inline CliResult runCli(const CliJob& job, int timeoutSeconds = 120) {
    return runConcurrently({job}, timeoutSeconds).front();
}

inline CliResult runCli(const std::filesystem::path& cwd, const std::string& args, int timeoutSeconds = 120,
                        const std::string& prefix = "") {
    return runCli(CliJob{cwd, args, prefix}, timeoutSeconds);
}

inline std::string readBytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void writeBytes(const std::filesystem::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
}

// Every file and folder under `root` with its contents ("<dir>" for folders, "<special>" for
// FIFOs and other files that are not regular, which are never read).
inline std::map<std::string, std::string> snapshot(const std::filesystem::path& root) {
    namespace fs = std::filesystem;
    std::map<std::string, std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(root)) {
        const std::string name = fs::relative(e.path(), root).string();
        if (e.is_symlink()) files[name] = "<link " + fs::read_symlink(e.path()).string() + ">";
        else if (e.is_directory()) files[name] = "<dir>";
        else if (e.is_regular_file()) files[name] = readBytes(e.path());
        else files[name] = "<special>";
    }
    return files;
}

// How the folder differs between two snapshots: files removed, changed or left behind.
inline std::vector<std::string> damage(const std::map<std::string, std::string>& before,
                                       const std::map<std::string, std::string>& after) {
    std::vector<std::string> out;
    for (const auto& [file, bytes] : before) {
        auto it = after.find(file);
        if (it == after.end()) out.push_back(file + " was removed");
        else if (it->second != bytes) out.push_back(file + " was changed");
    }
    for (const auto& [file, bytes] : after)
        if (!before.count(file)) out.push_back(file + " was left behind");
    return out;
}

}  // namespace filmcomp::testing
