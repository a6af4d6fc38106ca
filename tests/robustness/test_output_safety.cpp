// Red team: outputs through the real command line when the write is interrupted (SIGINT,
// SIGTERM, SIGKILL, a file size limit), impossible (read-only folder, a folder in the way, /proc)
// or unusual (names of NAME_MAX bytes, a symlinked output), and reproducible from render to
// render. Whatever happens: no temporary left behind by a catchable end, the previous output
// byte-identical unless a complete new one replaced it, and leftovers of a SIGKILL removed by
// the next render into that folder.
#include <filmcomp/frames.h>

#include "tests/robustness/robustness_util.h"

#include <OpenImageIO/imageio.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <thread>

namespace filmcomp::testing::robustness {
namespace {

using Clock = std::chrono::steady_clock;

constexpr char kTemporaryPrefix[] = ".filmcomp-tmp-";

// A small Constant written to `file`.
std::string writeScene(const std::string& file) {
    return sceneHeader() + "  - {id: c, type: Constant, size: [4, 4]}\n  - {id: out, type: Write, in: c, file: " + file +
           "}\n";
}

// The temporaries filmcomp has in `folder` (names only).
std::vector<std::string> temporariesIn(const fs::path& folder) {
    std::vector<std::string> found;
    for (const auto& entry : fs::directory_iterator(folder)) {
        const std::string name = entry.path().filename().string();
        if (name.rfind(kTemporaryPrefix, 0) == 0) found.push_back(name);
    }
    return found;
}

// `filmcomp render scene.yaml` started in the background in `cwd`, so a test can signal it
// mid-write. Its signals start at their default actions as under an interactive shell (a
// script's background job would have SIGINT ignored); its output goes to a file of its own.
class BackgroundRender {
public:
    explicit BackgroundRender(const fs::path& cwd) : log_(logDir_.path() / "log") {
        // Everything the child needs is made before fork: between fork and exec only
        // async-signal-safe calls are allowed in a threaded program.
        const std::string cli = FILMCOMP_CLI, folder = cwd.string(), log = log_.string();
        std::vector<std::string> args = {cli, "render", "scene.yaml", "--quiet"};
        std::vector<char*> argv;
        for (std::string& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        start_ = Clock::now();
        pid_ = ::fork();
        if (pid_ == 0) {
            const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            const int in = ::open("/dev/null", O_RDONLY);
            if (out < 0 || in < 0 || ::chdir(folder.c_str()) != 0) ::_exit(126);
            ::dup2(in, 0);
            ::dup2(out, 1);
            ::dup2(out, 2);
            for (int number : {SIGINT, SIGTERM, SIGHUP}) ::signal(number, SIG_DFL);
            sigset_t none;
            sigemptyset(&none);
            ::sigprocmask(SIG_SETMASK, &none, nullptr);
            ::execv(argv[0], argv.data());
            ::_exit(127);
        }
    }
    ~BackgroundRender() {
        if (pid_ > 0 && !finished_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
    }
    BackgroundRender(const BackgroundRender&) = delete;
    BackgroundRender& operator=(const BackgroundRender&) = delete;

    // Waits until a temporary file appears in `folder` (true) or the render ends first or takes
    // more than `seconds` (false).
    bool waitForTemporary(const fs::path& folder, int seconds) {
        while (Clock::now() - start_ < std::chrono::seconds(seconds)) {
            if (!temporariesIn(folder).empty()) return true;
            if (poll()) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return false;
    }

    // Waits until `file` exists (true) or the render ends first or takes more than `seconds`.
    bool waitForFile(const fs::path& file, int seconds) {
        while (Clock::now() - start_ < std::chrono::seconds(seconds)) {
            if (fs::exists(file)) return true;
            if (poll()) return false;
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        return false;
    }

    void signal(int number) const { ::kill(pid_, number); }

    // How it ended, waiting at most `seconds` more (then killed: timedOut).
    CliResult wait(int seconds) {
        const auto deadline = Clock::now() + std::chrono::seconds(seconds);
        while (!poll() && Clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
        CliResult r;
        if (!finished_) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, &status_, 0);
            finished_ = true;
            r.timedOut = true;
        }
        r.signalled = WIFSIGNALED(status_);
        r.status = r.signalled ? 128 + WTERMSIG(status_) : WEXITSTATUS(status_);
        r.out = readBytes(log_);
        return r;
    }

private:
    bool poll() {
        if (!finished_ && ::waitpid(pid_, &status_, WNOHANG) == pid_) finished_ = true;
        return finished_;
    }

    TempDir logDir_;
    fs::path log_;
    Clock::time_point start_;
    pid_t pid_ = -1;
    int status_ = 0;
    bool finished_ = false;
};

// Generous bounds: the machine is shared, and AddressSanitizer runs about three times slower.
constexpr int kStartSeconds = 240;
constexpr int kEndSeconds = 60;

// A render whose write lasts seconds (3500 x 3500 x 8 zip-compressed floats), so that a signal
// sent as soon as its temporary file appears arrives while the image is being written.
std::string longWriteScene() {
    return sceneHeader() + "  - {id: c, type: Checkerboard, size: [3500, 3500], square: 3}\n" +
           "  - {id: aovs, type: Shuffle, in: c, channels: {R: R, G: G, B: B, A: A, aov.R: G, aov.G: B, aov.B: R, "
           "aov.A: A}}\n" +
           "  - {id: out, type: Write, in: aovs, file: out.exr, compression: zip}\n";
}

// Sends `number` to a long render once it is writing out.exr over the fixture's previous one.
CliResult interruptWrite(RobustFolder& f, int number) {
    f.scene(longWriteScene());
    for (int attempt = 1;; ++attempt) {
        BackgroundRender render(f.dir());
        EXPECT_TRUE(render.waitForTemporary(f.dir(), kStartSeconds)) << "the render never started writing";
        render.signal(number);
        CliResult r = render.wait(kEndSeconds);
        // The render won the race and finished first (the test process was not scheduled for
        // seconds): nothing was interrupted, so interrupt another one.
        const bool finishedFirst = r.status == 0 && !r.signalled;
        if (!finishedFirst || attempt == 3) return r;
        writeBytes(f.path("out.exr"), plateExrBytes());
    }
}

void expectInterruptedCleanly(int number) {
    RobustFolder f;
    const CliResult r = interruptWrite(f, number);
    EXPECT_FALSE(r.timedOut) << r.out;
    // Ended by the signal itself, as the shell reports it (130 for SIGINT, 143 for SIGTERM).
    EXPECT_TRUE(r.signalled) << r.out;
    EXPECT_EQ(r.status, 128 + number) << r.out;
    EXPECT_EQ(temporariesIn(f.dir()), std::vector<std::string>{});
    EXPECT_EQ(readBytes(f.path("out.exr")), plateExrBytes());
}

TEST(OutputSafety, SigintDuringTheWriteLeavesNoTemporaryAndThePreviousOutput) { expectInterruptedCleanly(SIGINT); }

TEST(OutputSafety, SigtermDuringTheWriteLeavesNoTemporaryAndThePreviousOutput) { expectInterruptedCleanly(SIGTERM); }

// A render whose tiles take minutes (500-px stains over a 4000 x 4000 frame): a signal must stop
// it inside its tiles, not after them.
std::string longComputeScene() {
    return sceneHeader() + "  - {id: c, type: Checkerboard, size: [4000, 4000], square: 9}\n" +
           "  - {id: film, type: ToFilmSpace, in: c}\n  - {id: blur, type: Defocus, in: film, size: 500}\n" +
           "  - {id: back, type: FromFilmSpace, in: blur}\n  - {id: out, type: Write, in: back, file: out.exr}\n";
}

TEST(OutputSafety, SignalDuringTheComputationCancelsTheRender) {
    for (int number : {SIGINT, SIGTERM}) {
        RobustFolder f;
        f.scene(longComputeScene());
        BackgroundRender render(f.dir());
        std::this_thread::sleep_for(std::chrono::seconds(2));  // past loading, into the tiles
        render.signal(number);
        const CliResult r = render.wait(kEndSeconds);
        EXPECT_FALSE(r.timedOut) << "the render did not stop: " << r.out;
        EXPECT_TRUE(r.signalled) << r.out;
        EXPECT_EQ(r.status, 128 + number) << r.out;
        EXPECT_EQ(temporariesIn(f.dir()), std::vector<std::string>{});
        EXPECT_EQ(readBytes(f.path("out.exr")), plateExrBytes());
    }
}

TEST(OutputSafety, SignalDuringAShotKeepsTheFramesDoneAndTheRestResumes) {
    RobustFolder f;
    f.scene("filmcomp: 1\nsettings: {frames: 1-40}\nnodes:\n"
            "  - {id: c, type: Checkerboard, size: [1500, 1500], square: {keys: [[1, 4], [40, 44]]}}\n"
            "  - {id: film, type: ToFilmSpace, in: c}\n  - {id: blur, type: Defocus, in: film, size: 60}\n"
            "  - {id: back, type: FromFilmSpace, in: blur}\n  - {id: out, type: Write, in: back, file: out.####.exr}\n");
    BackgroundRender render(f.dir());
    ASSERT_TRUE(render.waitForFile(f.path("out.0002.exr"), kStartSeconds)) << render.wait(0).out;
    render.signal(SIGTERM);
    const CliResult r = render.wait(kEndSeconds);
    EXPECT_EQ(r.status, 128 + SIGTERM) << r.out;
    EXPECT_EQ(temporariesIn(f.dir()), std::vector<std::string>{});
    int done = 0;
    while (fs::exists(f.path(filmcomp::frameFile("out.####.exr", done + 1)))) ++done;
    ASSERT_GE(done, 2);
    ASSERT_LT(done, 40) << "the shot ended before the signal";
    const std::string first = readBytes(f.path("out.0001.exr"));
    const CliResult resumed = f.run("render scene.yaml --skip-existing --frames 1-" + std::to_string(done + 1) +
                                    " --progress lines");
    EXPECT_EQ(resumed.status, 0) << resumed.out;
    EXPECT_NE(resumed.out.find("frame " + std::to_string(done) + " skipped"), std::string::npos) << resumed.out;
    EXPECT_NE(resumed.out.find("frame " + std::to_string(done + 1) + " done in"), std::string::npos) << resumed.out;
    EXPECT_EQ(readBytes(f.path("out.0001.exr")), first);
}

TEST(OutputSafety, SigkillLeftoverIsRemovedByTheNextRenderIntoTheFolder) {
    RobustFolder f;
    const CliResult r = interruptWrite(f, SIGKILL);
    EXPECT_EQ(r.status, 128 + SIGKILL) << r.out;
    // SIGKILL cannot be caught: the half file stays, the previous output too.
    const std::vector<std::string> left = temporariesIn(f.dir());
    ASSERT_EQ(left.size(), 1u);
    EXPECT_EQ(readBytes(f.path("out.exr")), plateExrBytes());

    f.scene(constantScene());
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_TRUE(f.untouched({"work/out.exr", "work/" + left[0]}));
    EXPECT_EQ(temporariesIn(f.dir()), std::vector<std::string>{});
}

// Under this file size limit (64 blocks) a 512 x 512 float EXR (1 MB) cannot be written.
constexpr char kFileSizeLimit[] = "ulimit -f 64 &&";
const std::string kOverTheLimit = sceneHeader() +
                                  "  - {id: c, type: Checkerboard, size: [512, 512], square: 3}\n"
                                  "  - {id: out, type: Write, in: c, file: out.exr, compression: none}\n";

TEST(OutputSafety, FileTooLargeForTheDiskFailsCleanly) {
    // With SIGXFSZ ignored, a write over the limit fails as on a full disk.
    RobustFolder f;
    f.scene(kOverTheLimit);
    const CliResult r = f.run("render scene.yaml --quiet", 120, std::string("trap '' XFSZ && ") + kFileSizeLimit);
    EXPECT_TRUE(cleanFailure(r, {"node 'out'", "cannot write 'out.exr'"}));
    // The message names the output, not the temporary file the library was writing.
    EXPECT_EQ(r.out.find(kTemporaryPrefix), std::string::npos) << r.out;
    EXPECT_TRUE(f.untouched());
}

TEST(OutputSafety, ProcessKilledByTheFileSizeLimitLeavesALeftoverTheNextRenderRemoves) {
    RobustFolder f;
    f.scene(kOverTheLimit);
    const CliResult r = f.run("render scene.yaml --quiet", 120, kFileSizeLimit);
    EXPECT_EQ(r.status, 128 + SIGXFSZ) << r.out;
    EXPECT_EQ(temporariesIn(f.dir()).size(), 1u);
    EXPECT_EQ(readBytes(f.path("out.exr")), plateExrBytes());

    f.scene(constantScene());
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_EQ(temporariesIn(f.dir()), std::vector<std::string>{});
}

// This host's tag in temporary names, from the leftover a killed render leaves.
std::string thisHostTag() {
    RobustFolder f;
    f.scene(kOverTheLimit);
    f.run("render scene.yaml --quiet", 120, kFileSizeLimit);
    const std::vector<std::string> left = temporariesIn(f.dir());
    return left.size() == 1 ? left[0].substr(std::string(kTemporaryPrefix).size(), 12) : "";
}

TEST(OutputSafety, LeftoversOfOtherHostsAndLiveProcessesSurviveARender) {
    const std::string host = thisHostTag();
    ASSERT_EQ(host.size(), 12u);
    const std::string other = host == "aaaaaaaaaaaa" ? "bbbbbbbbbbbb" : "aaaaaaaaaaaa";
    RobustFolder f;
    auto leftover = [&](const std::string& h, int pid) {
        return std::string(kTemporaryPrefix) + h + "-" + std::to_string(pid) + "-00c0ffee-out.exr";
    };
    // Over NFS, a farm machine's file: its process id means nothing here, even a dead one.
    f.write(leftover(other, 999999), "another host is writing this");
    f.write(leftover(host, 1), "a live process of this host is writing this");
    f.write(".out.exr.tmp-999999-1a2b.exr", "not in filmcomp's format");
    f.scene(constantScene());
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(OutputSafety, OutputNameOf240CharactersRenders) {
    RobustFolder f;
    const std::string name = std::string(236, 'x') + ".exr";
    f.scene(writeScene(name));
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_TRUE(f.untouched({"work/" + name}));
    EXPECT_TRUE(fs::is_regular_file(f.path(name)));
}

TEST(OutputSafety, OutputNameOfNameMaxBytesReplacesThePreviousOne) {
    RobustFolder f;
    const std::string name = std::string(251, 'y') + ".tif";
    f.write(name, "an older render");
    f.scene(writeScene(name));
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_TRUE(f.untouched({"work/" + name}));
    EXPECT_NE(readBytes(f.path(name)), "an older render");
}

// A render writing `file` fails with one clean line naming it and containing `why`, and
// touches nothing.
void expectWriteFailsCleanly(RobustFolder& f, const std::string& file, const std::string& why,
                             const std::string& prefix = "") {
    SCOPED_TRACE(file);
    f.scene(writeScene(file));
    EXPECT_TRUE(cleanFailure(f.run("render scene.yaml --quiet", 60, prefix),
                             {"node 'out'", "cannot write '" + file + "': " + why}));
    EXPECT_TRUE(f.untouched());
}

TEST(OutputSafety, WriteIntoAReadOnlyFolderFailsCleanly) {
    RobustFolder f;
    f.write("renders/out.exr", plateExrBytes());
    const fs::perms readOnly = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                               fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
    fs::permissions(f.path("renders"), readOnly);
    const std::optional<std::string> prefix = unprivilegedPrefix();
    if (!prefix) GTEST_SKIP() << "root, and user nobody cannot run this build (setpriv, folder permissions)";
    expectWriteFailsCleanly(f, "renders/out.exr", "Permission denied", *prefix);
    fs::permissions(f.path("renders"), fs::perms::owner_all);
}

// validate sees what the render would meet: a folder to be made inside one that is read-only.
TEST(OutputSafety, ValidateFindsAReadOnlyFolder) {
    RobustFolder f;
    f.write("renders/keep.txt", "kept");
    const fs::perms readOnly = fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                               fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec;
    fs::permissions(f.path("renders"), readOnly);
    const std::optional<std::string> prefix = unprivilegedPrefix();
    if (!prefix) GTEST_SKIP() << "root, and user nobody cannot run this build (setpriv, folder permissions)";
    f.scene(writeScene("renders/shot/out.exr"));
    const CliResult validate = f.run("validate scene.yaml", 60, *prefix);
    EXPECT_TRUE(cleanFailure(validate, {"scene.yaml:", "node 'out'", "cannot write 'renders/shot/out.exr': Permission denied"}));
    EXPECT_EQ(validate.out, f.run("render scene.yaml --quiet", 60, *prefix).out);
    EXPECT_TRUE(f.untouched());
    fs::permissions(f.path("renders"), fs::perms::owner_all);
}

TEST(OutputSafety, WriteOverADirectoryFailsCleanly) {
    RobustFolder f;
    f.write("a_folder.exr/keep.txt", "kept");
    expectWriteFailsCleanly(f, "a_folder.exr", "Is a directory");
}

TEST(OutputSafety, WriteUnderARegularFileFailsCleanly) {
    RobustFolder f;
    f.write("notes.txt", "notes");
    expectWriteFailsCleanly(f, "notes.txt/out.exr", "Not a directory");
}

TEST(OutputSafety, WriteIntoProcFailsCleanly) {
    RobustFolder f;
    for (const char* file : {"/proc/out.exr", "/proc/filmcomp-nowhere/out.exr"})
        expectWriteFailsCleanly(f, file, "No such file or directory");
    // Refused when the file is made (no such file), or in some containers already when the
    // render checks that it may create files there (operation not permitted).
    expectWriteFailsCleanly(f, "/proc/self/out.exr", "");
}

TEST(OutputSafety, SymlinkedOutputStaysALinkAndTheLinkedFileIsReplaced) {
    RobustFolder f;
    f.write("elsewhere/real.exr", "an older render");
    fs::create_symlink("elsewhere/real.exr", f.path("out_link.exr"));
    f.scene(writeScene("out_link.exr"));
    EXPECT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_TRUE(f.untouched({"work/elsewhere/real.exr"}));
    EXPECT_TRUE(fs::is_symlink(f.path("out_link.exr")));
    EXPECT_NE(readBytes(f.path("elsewhere/real.exr")), "an older render");
    EXPECT_EQ(temporariesIn(f.path("elsewhere")), std::vector<std::string>{});
}

std::string everyFormatScene() {
    return sceneHeader() + "  - {id: c, type: Checkerboard, size: [48, 32], square: 8}\n" +
           "  - {id: exr, type: Write, in: c, file: out.exr}\n" +
           "  - {id: tif, type: Write, in: c, file: out.tif}\n" +
           "  - {id: png, type: Write, in: c, file: out.png}\n";
}

TEST(OutputSafety, TwoRendersGiveByteIdenticalFiles) {
    RobustFolder f;
    f.scene(everyFormatScene());
    ASSERT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    const std::string exr = readBytes(f.path("out.exr")), tif = readBytes(f.path("out.tif")),
                      png = readBytes(f.path("out.png"));
    // A stamp of the time of writing has a resolution of one second.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    ASSERT_TRUE(succeeded(f.run("render scene.yaml --quiet")));
    EXPECT_EQ(readBytes(f.path("out.exr")), exr);
    EXPECT_EQ(readBytes(f.path("out.tif")), tif);
    EXPECT_EQ(readBytes(f.path("out.png")), png);
}

TEST(OutputSafety, TimestampPutsTheWriteTimeIn) {
    RobustFolder f;
    f.scene(everyFormatScene());
    const std::time_t before = std::time(nullptr);
    ASSERT_TRUE(succeeded(f.run("render scene.yaml --quiet --timestamp")));
    const std::time_t after = std::time(nullptr);
    for (const char* name : {"out.exr", "out.tif"}) {
        SCOPED_TRACE(name);
        auto in = OIIO::ImageInput::open(f.path(name).string());
        ASSERT_TRUE(in) << OIIO::geterror();
        const std::string stamp = in->spec().get_string_attribute("DateTime");
        std::tm local{};
        ASSERT_NE(strptime(stamp.c_str(), "%Y:%m:%d %H:%M:%S", &local), nullptr) << "'" << stamp << "'";
        local.tm_isdst = -1;
        EXPECT_GE(std::mktime(&local), before);
        EXPECT_LE(std::mktime(&local), after);
    }
}

}  // namespace
}  // namespace filmcomp::testing::robustness
