// `filmcomp farm submit|status`: one Slurm array job per submission, one task per chunk of
// frames. Slurm's own commands (sbatch, squeue) do the work; they are run with argument vectors,
// never through a shell, so no path or value is ever re-parsed.
#include "engine/cli/farm.h"
#include "engine/cli/shot_frames.h"

#include <filmcomp/error.h>
#include <filmcomp/frames.h>
#include <filmcomp/output_file.h>
#include <filmcomp/scene.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace filmcomp {

namespace {

constexpr int kExitError = 1;

// The batch script every task runs. It holds no paths or values of its own: its arguments are
// each task's frame list, "--", then the render command, which it runs with its task's list.
// The last line it logs is how a task that has left Slurm's queue is still judged.
constexpr const char* kTaskScriptName = "filmcomp-farm-task.sh";
constexpr const char* kTaskScript = R"(#!/bin/sh
# Written by `filmcomp farm submit`: one task of a Slurm array job. Arguments: every task's frame
# list, "--", then the render command; task N renders the Nth list.
n=0
frames=
while [ "$#" -gt 0 ] && [ "$1" != "--" ]; do
  [ "$n" -eq "${SLURM_ARRAY_TASK_ID:-0}" ] && frames=$1
  n=$((n + 1))
  shift
done
shift
echo "filmcomp farm: job ${SLURM_ARRAY_JOB_ID} task ${SLURM_ARRAY_TASK_ID} on $(hostname): frames $frames"
"$@" --frames "$frames"
status=$?
echo "filmcomp farm: task ${SLURM_ARRAY_TASK_ID} ended with exit status $status"
exit $status
)";
constexpr const char* kTaskEndPrefix = "filmcomp farm: task ";
constexpr const char* kTaskEndMarker = " ended with exit status ";

constexpr double kSlurmCommandSeconds = 30;  // one sbatch or squeue call
constexpr double kSlurmSilenceSeconds = 120;  // --wait gives up after Slurm is silent this long


// ---------------------------------------------------------------------------------------------
// Running Slurm's commands

struct Finished {
    int status = 0;  // exit status, or 128 + signal
    std::string out, err;
};

std::string firstLine(const std::string& text) {
    std::string line = text.substr(0, text.find('\n'));
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    return line;
}

std::string lastLine(std::string text) {
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
    const size_t eol = text.rfind('\n');
    return eol == std::string::npos ? text : text.substr(eol + 1);
}

// The full path of `program` found on PATH, "" when absent.
std::string onPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "");
    for (std::string dir; std::getline(dirs, dir, ':');) {
        const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
        if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate)) return candidate;
    }
    return "";
}

// The full path of one of Slurm's commands; throws Error saying how to get Slurm when absent.
std::string slurmProgram(const std::string& program) {
    const std::string path = onPath(program);
    if (path.empty())
        throw Error("Slurm is not installed (no " + program + " on PATH): apt-get install slurm-client, or see "
                    "scripts/slurm_local.sh for a one-machine cluster");
    return path;
}

// Runs `argv` (argv[0] looked up on PATH) with no input, collecting what it prints; killed after
// `timeout` seconds, so a hung slurmctld never hangs filmcomp. Throws Error when it cannot start
// or does not finish in time.
Finished run(const std::vector<std::string>& argv, double timeout) {
    int out[2], err[2];
    if (::pipe(out) != 0) throw Error("cannot create a pipe: " + std::string(std::strerror(errno)));
    if (::pipe(err) != 0) {
        ::close(out[0]);
        ::close(out[1]);
        throw Error("cannot create a pipe: " + std::string(std::strerror(errno)));
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, out[1], 1);
    posix_spawn_file_actions_adddup2(&actions, err[1], 2);
    for (int fd : {out[0], out[1], err[0], err[1]}) posix_spawn_file_actions_addclose(&actions, fd);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = 0;
    const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(out[1]);
    ::close(err[1]);
    if (spawned != 0) {
        ::close(out[0]);
        ::close(err[0]);
        throw Error("cannot run " + argv[0] + ": " + std::strerror(spawned));
    }
    Finished f;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
    pollfd fds[2] = {{out[0], POLLIN, 0}, {err[0], POLLIN, 0}};
    std::string* sinks[2] = {&f.out, &f.err};
    int open = 2;
    while (open > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        if (left.count() <= 0) break;
        if (::poll(fds, 2, int(left.count())) < 0) {
            if (errno == EINTR) continue;  // revents are stale: poll again
            break;
        }
        for (int i = 0; i < 2; ++i) {
            if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
            char buffer[4096];
            const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
            if (n > 0) sinks[i]->append(buffer, size_t(n));
            else if (n == 0 || errno != EINTR) {
                ::close(fds[i].fd);
                fds[i].fd = -1;
                --open;
            }
        }
    }
    for (const pollfd& p : fds)
        if (p.fd >= 0) ::close(p.fd);
    if (open > 0) ::kill(pid, SIGKILL);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (open > 0)
        throw Error(argv[0] + " did not answer within " + std::to_string(int(timeout)) + " s (is slurmctld running?)");
    f.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return f;
}

// ---------------------------------------------------------------------------------------------
// Chunks of frames

// A frame list parseFrames reads back as exactly `frames`: runs of consecutive frames as "a-b".
std::string frameListText(const std::vector<int>& frames) {
    std::string text;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        text += (text.empty() ? "" : ",") + std::to_string(frames[i]);
        if (j > i) text += "-" + std::to_string(frames[j]);
        i = j + 1;
    }
    return text;
}

std::vector<std::string> chunkLists(const std::vector<int>& frames, size_t chunk) {
    std::vector<std::string> lists;
    for (size_t i = 0; i < frames.size(); i += chunk)
        lists.push_back(frameListText({frames.begin() + long(i), frames.begin() + long(std::min(frames.size(), i + chunk))}));
    return lists;
}

// ---------------------------------------------------------------------------------------------
// Task states, from squeue or, once a task has left the queue, from its log's last line

struct Task {
    int index = -1;  // the array task id; -1 for a job that is not an array
    std::string frames;  // "" when the job is not filmcomp's
    std::string state;   // Slurm's (COMPLETED, FAILED, PENDING...), or GONE once out of the queue
    std::string reason;  // why it is pending, or why it failed
    int exitStatus = -1;  // the wait status Slurm reports, -1 = unknown
    std::string log;
    bool listed = false;  // squeue has shown it at least once
};

struct Job {
    std::string id, name;
    std::vector<Task> tasks;
};

bool finished(const std::string& state) {
    static const char* const kEnded[] = {"COMPLETED", "FAILED",     "CANCELLED", "TIMEOUT", "NODE_FAIL",
                                         "OUT_OF_MEMORY", "PREEMPTED", "BOOT_FAIL", "DEADLINE", "REVOKED",
                                         "SPECIAL_EXIT", "GONE"};
    return std::find_if(std::begin(kEnded), std::end(kEnded), [&](const char* s) { return state == s; }) !=
           std::end(kEnded);
}

// Slurm's output pattern for one task: its %A and %a filled in, %% unescaped.
std::string taskLog(const std::string& pattern, const std::string& jobId, int task) {
    std::string log;
    for (size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%' || i + 1 == pattern.size()) {
            log += pattern[i];
            continue;
        }
        const char c = pattern[++i];
        if (c == 'A') log += jobId;
        else if (c == 'a') log += std::to_string(task);
        else if (c == '%') log += '%';
        else log += std::string("%") + c;
    }
    return log;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, separator);) parts.push_back(part);
    return parts;
}

// The frame lists of a farm job, read back from its batch command ("script LIST... -- render...");
// {} for a job filmcomp did not submit. The lists hold no spaces, so squeue's space-joined
// command keeps them apart.
std::vector<std::string> chunksOfCommand(const std::string& command) {
    const std::vector<std::string> words = split(command, ' ');
    if (words.empty() || std::filesystem::path(words[0]).filename() != kTaskScriptName) return {};
    std::vector<std::string> lists;
    for (size_t i = 1; i < words.size() && words[i] != "--"; ++i) lists.push_back(words[i]);
    return lists;
}

// The job as squeue sees it, one entry per array task; nullopt when Slurm no longer (or never)
// knew it. Fields are split on a control character no path or command holds.
std::optional<Job> queryJob(const std::string& jobId) {
    const char sep = '\x1f';
    std::string format;
    for (const char* field : {"ArrayJobID", "ArrayTaskID", "State", "exit_code", "Reason", "Name", "STDOUT", "Command"})
        format += std::string(format.empty() ? "" : ",") + field + ":" + sep;
    const Finished f = run({"squeue", "--noheader", "--array", "--states=all", "--jobs=" + jobId, "--Format=" + format},
                           kSlurmCommandSeconds);
    if (f.status != 0) {
        if (f.err.find("Invalid job id") != std::string::npos) return std::nullopt;
        throw Error("squeue failed: " + firstLine(f.err.empty() ? f.out : f.err));
    }
    Job job;
    job.id = jobId;
    for (const std::string& line : split(f.out, '\n')) {
        const std::vector<std::string> field = split(line, sep);
        if (field.size() < 8) continue;
        auto trimmed = [](std::string s) {
            s.erase(s.find_last_not_of(' ') + 1);
            return s;
        };
        Task t;
        const std::string arrayId = trimmed(field[0]);
        t.index = std::isdigit(static_cast<unsigned char>(trimmed(field[1])[0])) ? std::atoi(field[1].c_str()) : -1;
        t.state = trimmed(field[2]);
        t.exitStatus = std::isdigit(static_cast<unsigned char>(trimmed(field[3])[0])) ? std::atoi(field[3].c_str()) : -1;
        t.reason = trimmed(field[4]);
        if (t.reason == "None") t.reason.clear();
        job.name = trimmed(field[5]);
        t.log = taskLog(trimmed(field[6]), arrayId, t.index);
        const std::vector<std::string> chunks = chunksOfCommand(field[7]);
        if (t.index >= 0 && size_t(t.index) < chunks.size()) t.frames = chunks[size_t(t.index)];
        job.tasks.push_back(t);
    }
    if (job.tasks.empty()) return std::nullopt;
    std::sort(job.tasks.begin(), job.tasks.end(), [](const Task& a, const Task& b) { return a.index < b.index; });
    return job;
}

// A task out of the queue: judged by the last line its batch script logged (none = it was killed).
void judgeByLog(Task& t) {
    std::ifstream in(t.log);
    std::string line, end;
    while (std::getline(in, line))
        if (line.rfind(kTaskEndPrefix, 0) == 0 && line.find(kTaskEndMarker) != std::string::npos) end = line;
    t.state = "GONE";
    if (end.empty()) {
        t.reason = "left Slurm's queue without logging its end";
        return;
    }
    const int code = std::atoi(end.c_str() + end.find(kTaskEndMarker) + std::strlen(kTaskEndMarker));
    t.exitStatus = code << 8;
    t.state = code == 0 ? "COMPLETED" : "FAILED";
}

bool succeeded(const Task& t) { return t.state == "COMPLETED" && t.exitStatus == 0; }

// "FAILED (exit status 1)", "CANCELLED (killed by signal 9)", "PENDING (Resources)".
std::string stateText(const Task& t) {
    std::string text = t.state;
    if (finished(t.state) && !succeeded(t) && t.exitStatus > 0) {
        if (t.exitStatus & 0x7f) text += " (killed by signal " + std::to_string(t.exitStatus & 0x7f) + ")";
        else text += " (exit status " + std::to_string(t.exitStatus >> 8) + ")";
    } else if (!t.reason.empty()) text += " (" + t.reason + ")";
    return text;
}

void printTasks(const Job& job) {
    std::map<std::string, int> counts;
    for (const Task& t : job.tasks) ++counts[t.state];
    std::cout << "job " << job.id << " (" << job.name << "): " << job.tasks.size() << " task"
              << (job.tasks.size() == 1 ? "" : "s");
    for (const auto& [state, n] : counts) std::cout << ", " << n << " " << state;
    std::cout << "\n";
    size_t framesWidth = 6, stateWidth = 5;
    for (const Task& t : job.tasks) {
        framesWidth = std::max(framesWidth, t.frames.size());
        stateWidth = std::max(stateWidth, stateText(t).size());
    }
    std::cout << std::left << std::setw(6) << "task" << std::setw(int(framesWidth) + 2) << "frames"
              << std::setw(int(stateWidth) + 2) << "state" << "log\n";
    for (const Task& t : job.tasks)
        std::cout << std::setw(6) << (t.index < 0 ? "-" : std::to_string(t.index))
                  << std::setw(int(framesWidth) + 2) << (t.frames.empty() ? "?" : t.frames)
                  << std::setw(int(stateWidth) + 2) << stateText(t) << t.log << "\n";
}

// Polls until every task of `job` (as submitted: frames and logs known, no states yet) has ended,
// reporting each change of state on stderr. Gives up (Error) only when Slurm stops answering,
// never because a render is long.
constexpr int kUnlistedGraceSeconds = 30;

Job waitForJob(Job job) {
    const std::string& jobId = job.id;
    const auto start = std::chrono::steady_clock::now();
    auto lastAnswer = start;
    for (;;) {
        std::optional<Job> seen;
        try {
            seen = queryJob(jobId);
            lastAnswer = std::chrono::steady_clock::now();
        } catch (const Error& e) {
            if (std::chrono::steady_clock::now() - lastAnswer > std::chrono::duration<double>(kSlurmSilenceSeconds))
                throw Error("job " + jobId + ": Slurm has not answered for " + std::to_string(int(kSlurmSilenceSeconds)) +
                            " s (" + e.what() + "); see `filmcomp farm status " + jobId + "` later");
            std::this_thread::sleep_for(std::chrono::seconds(2));
            continue;
        }
        bool allEnded = true;
        for (Task& t : job.tasks) {
            const Task* listed = nullptr;
            if (seen)
                for (const Task& s : seen->tasks)
                    if (s.index == t.index) listed = &s;
            if (listed) t.listed = true;
            if (listed && (listed->state != t.state || listed->reason != t.reason)) {
                t.state = listed->state;
                t.reason = listed->reason;
                t.exitStatus = listed->exitStatus;
                std::cerr << "filmcomp: job " << jobId << " task " << t.index << " (frames " << t.frames
                          << "): " << stateText(t) << "\n";
            } else if (!listed && !finished(t.state) &&
                       (t.listed || std::chrono::steady_clock::now() - start > std::chrono::seconds(kUnlistedGraceSeconds))) {
                // Out of the queue once it had been in it; or never listed at all (a busy
                // controller, a short MinJobAge), given time first.
                judgeByLog(t);
            }
            allEnded = allEnded && finished(t.state);
        }
        if (allEnded) return job;
        std::this_thread::sleep_for(std::chrono::seconds(1));
    }
}

// ---------------------------------------------------------------------------------------------
// Commands

struct SubmitOptions {
    std::string scene, partition, logDir;
    LoadOptions load;  // what the tasks' options do to the scene (frames: else settings.frames)
    size_t chunk = 10;
    int maxParallel = 0;  // 0 = no limit
    bool wait = false;
    std::vector<std::string> renderArgs;  // passed on to every task's render
};

SubmitOptions parseSubmit(const cli::Command& command, const std::vector<std::string>& args) {
    SubmitOptions o;
    for (size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= args.size()) throw UsageError(a + " needs a value");
            return args[++i];
        };
        if (a.empty() || a[0] != '-') {
            if (!o.scene.empty()) throw UsageError("unexpected argument '" + a + "'");
            o.scene = a;
            continue;
        }
        const std::string& flag = cli::optionOf(command, a).name();
        auto passOn = [&](const std::string& value) { o.renderArgs.insert(o.renderArgs.end(), {flag, value}); };
        // Read as render reads them, so a task never fails on what submit could see; each task
        // gets its own --frames.
        const auto sceneValue = [&] {
            const std::string value = next();
            if (flag != "--frames") passOn(value);
            return value;
        };
        if (readSceneOption(flag, sceneValue, o.load)) continue;
        if (flag == "--chunk") o.chunk = size_t(parseWhole(flag, next(), 1, long(kMaxFrames)));
        else if (flag == "--max-parallel") o.maxParallel = int(parseWhole(flag, next(), 1, 100000));
        else if (flag == "--partition") {
            o.partition = next();
            if (o.partition.empty()) throw UsageError("--partition needs a partition name");
        }
        else if (flag == "--log-dir") o.logDir = next();
        else if (flag == "--wait") o.wait = true;
        else if (flag == "--threads") passOn(std::to_string(parseWhole(flag, next(), 0, 1024)));
        else if (flag == "--tile-size") passOn(std::to_string(parseWhole(flag, next(), 8, 4096)));
        else throw std::logic_error("farm submit lists " + flag + " but does not read it");
    }
    if (o.scene.empty()) throw UsageError("needs a scene file");
    return o;
}

// A job name Slurm takes as is: no '%' (an output pattern symbol) and nothing a shell would mind
// when someone copies it from squeue.
std::string jobName(const std::filesystem::path& scene) {
    std::string name = "filmcomp-";
    for (char c : scene.stem().string()) name += std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' ? c : '_';
    return name;
}

// A path as sbatch's --output takes it: '%' doubled so only the %A and %a filmcomp adds are
// patterns. A backslash would turn every pattern off, so it is refused.
std::string slurmPattern(const std::filesystem::path& dir, const std::string& flag) {
    std::string escaped;
    for (char c : dir.string()) {
        if (c == '\\') throw Error(flag + " " + dir.string() + ": Slurm cannot take a backslash in a log path");
        escaped += c == '%' ? "%%" : std::string(1, c);
    }
    return escaped;
}

std::string selfPath() {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) throw Error("cannot find the running filmcomp (/proc/self/exe): " + ec.message());
    return self.string();
}

int submit(const SubmitOptions& o) {
    // Checked here, not by every task: a scene that cannot load, a frame a node refuses, a missing
    // input frame or two frames (maybe of two tasks) writing one file fail once, before any job.
    const Scene loaded = loadScene(o.scene, o.load);
    shotOutputs(loaded);
    const std::vector<int>& frames = loaded.settings.frames;
    if (frames.empty()) throw Error("farm submit " + o.scene + ": the scene is a still: give --frames or settings.frames");
    const std::string sbatch = slurmProgram("sbatch");
    namespace fs = std::filesystem;
    const fs::path scene = fs::absolute(o.scene).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(scene, ec)) throw Error("scene " + o.scene + ": no such file");
    const fs::path logDir = o.logDir.empty() ? scene.parent_path() / "filmcomp-farm" : fs::absolute(o.logDir).lexically_normal();
    const std::string dirFlag = o.logDir.empty() ? "log folder" : "--log-dir";
    fs::create_directories(logDir, ec);
    if (ec) throw Error(dirFlag + " " + logDir.string() + ": cannot create it: " + ec.message());
    const std::string script = (logDir / kTaskScriptName).string();
    writeFileAtomically(script, kTaskScript);

    const std::vector<std::string> chunks = chunkLists(frames, o.chunk);
    const std::string name = jobName(scene);
    const std::string logPattern = slurmPattern(logDir, dirFlag) + "/" + name + "_%A_%a.log";
    std::string array = "--array=0-" + std::to_string(chunks.size() - 1);
    if (o.maxParallel > 0) array += "%" + std::to_string(o.maxParallel);
    std::vector<std::string> argv = {sbatch, "--parsable", "--job-name=" + name, array, "--output=" + logPattern};
    if (!o.partition.empty()) argv.push_back("--partition=" + o.partition);
    argv.push_back(script);
    argv.insert(argv.end(), chunks.begin(), chunks.end());
    argv.insert(argv.end(), {"--", selfPath(), "render", scene.string(), "--skip-existing", "--progress", "lines"});
    argv.insert(argv.end(), o.renderArgs.begin(), o.renderArgs.end());

    const Finished f = run(argv, kSlurmCommandSeconds);
    if (f.status != 0) {
        const std::string why = lastLine(f.err.empty() ? f.out : f.err);
        // What sbatch says when it finds no slurm.conf is no hint of where one comes from.
        const bool noCluster = why.find("configuration source") != std::string::npos;
        throw Error("sbatch failed: " + why +
                    (noCluster ? " (no cluster configured: set SLURM_CONF, or start one with scripts/slurm_local.sh start)" : ""));
    }
    const std::string printed = firstLine(f.out);
    const std::string jobId = printed.substr(0, printed.find(';'));  // "ID;cluster" on federations
    if (jobId.empty() || !std::all_of(jobId.begin(), jobId.end(), ::isdigit))
        throw Error("sbatch printed no job id: '" + printed + "'");
    std::cout << jobId << std::endl;
    std::cerr << "filmcomp: job " << jobId << ": " << frames.size() << " frames in " << chunks.size() << " task"
              << (chunks.size() == 1 ? "" : "s") << ", logs " << (logDir / (name + "_" + jobId + "_N.log")).string()
              << "\n";
    if (!o.wait) return 0;

    Job job{jobId, name, {}};
    for (size_t i = 0; i < chunks.size(); ++i) {
        Task t;
        t.index = int(i);
        t.frames = chunks[i];
        t.log = taskLog(logPattern, jobId, t.index);
        job.tasks.push_back(t);
    }
    job = waitForJob(job);
    printTasks(job);
    int failures = 0;
    for (const Task& t : job.tasks)
        if (!succeeded(t)) {
            ++failures;
            std::cerr << "filmcomp: error: job " << jobId << " task " << t.index << " (frames " << t.frames
                      << ") " << stateText(t) << ": see " << t.log << "\n";
        }
    return failures ? kExitError : 0;
}

}  // namespace

int farmStatus(const std::vector<std::string>& args) {
    if (args.empty()) throw UsageError("needs a job id");
    if (args.size() > 1) throw UsageError("unexpected argument '" + args[1] + "'");
    const std::string& jobId = args[0];
    if (jobId.empty() || !std::all_of(jobId.begin(), jobId.end(), ::isdigit))
        throw UsageError("expects a job id (a number), got '" + jobId + "'");
    slurmProgram("squeue");
    std::optional<Job> job = queryJob(jobId);
    if (!job) throw Error("job " + jobId + ": not in Slurm's queue (unknown, or ended longer ago than its MinJobAge)");
    printTasks(*job);
    return 0;
}

int farmSubmit(const cli::Command& command, const std::vector<std::string>& args) {
    return submit(parseSubmit(command, args));
}

}  // namespace filmcomp
