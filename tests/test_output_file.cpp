// The atomic-output unit (TemporaryOutput, writeFileAtomically, the signal handlers) on its own,
// and what Write makes with it: names within NAME_MAX, stale leftovers, reproducible files.
#include "tests/cli_harness.h"
#include "tests/test_util.h"

#include <filmcomp/output_file.h>

#include <OpenImageIO/imageio.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <functional>

namespace {

namespace fs = std::filesystem;
using filmcomp::Engine;
using filmcomp::Error;
using filmcomp::GraphBuilder;
using filmcomp::RenderOptions;
using filmcomp::TemporaryOutput;
using filmcomp::Value;
using filmcomp::writeFileAtomically;
using filmcomp::testing::readBytes;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeBytes;
using ::testing::HasSubstr;
using ::testing::StartsWith;

std::vector<std::string> filesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// The parts of a temporary's name .filmcomp-tmp-HOST-PID-RANDOM-REST, each checked.
struct TemporaryName {
    std::string host, pid, random, rest;
    bool valid = false;
};

TemporaryName temporaryNameParts(const std::string& name) {
    const std::string prefix = ".filmcomp-tmp-";
    TemporaryName parts;
    if (name.rfind(prefix, 0) != 0) return parts;
    std::string* fields[] = {&parts.host, &parts.pid, &parts.random};
    size_t at = prefix.size();
    for (std::string* field : fields) {
        const size_t dash = name.find('-', at);
        if (dash == std::string::npos) return parts;
        *field = name.substr(at, dash - at);
        at = dash + 1;
    }
    parts.rest = name.substr(at);
    auto only = [](const std::string& text, const char* digits) {
        return !text.empty() && text.find_first_not_of(digits) == std::string::npos;
    };
    parts.valid = parts.host.size() == 12 && only(parts.host, "0123456789abcdef") && only(parts.pid, "0123456789") &&
                  parts.random.size() == 8 && only(parts.random, "0123456789abcdef");
    return parts;
}

// This host's tag, as TemporaryOutput writes it.
std::string thisHost() {
    TempDir dir;
    const TemporaryOutput probe(dir.file("probe.txt"));
    return temporaryNameParts(fs::path(probe.path()).filename().string()).host;
}

// A process id that existed a moment ago and no longer does.
pid_t deadPid() {
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    ::waitpid(child, nullptr, 0);
    return child;
}

std::string leftoverName(const std::string& host, pid_t pid, const std::string& rest) {
    return ".filmcomp-tmp-" + host + "-" + std::to_string(pid) + "-0123abcd-" + rest;
}

TEST(OutputFile, TemporaryNameIsRecognisableAndKeepsTheExtension) {
    TempDir dir;
    const TemporaryOutput temporary(dir.file("shot010.0001.exr"));
    EXPECT_EQ(temporary.target(), dir.file("shot010.0001.exr"));
    EXPECT_EQ(fs::path(temporary.path()).parent_path(), dir.path());
    const std::string name = fs::path(temporary.path()).filename().string();
    const TemporaryName parts = temporaryNameParts(name);
    ASSERT_TRUE(parts.valid) << name;
    EXPECT_EQ(parts.pid, std::to_string(::getpid()));
    EXPECT_EQ(parts.rest, "shot010.0001.exr");
    EXPECT_TRUE(fs::is_regular_file(temporary.path()));  // created, so the name is reserved
}

TEST(OutputFile, TemporaryNamesStayWithinNameMaxForLongTargets) {
    TempDir dir;
    for (size_t length : {200, 240, 250, 255}) {
        const std::string target = dir.file(std::string(length - 4, 'n') + ".exr");
        TemporaryOutput temporary(target);
        const std::string name = fs::path(temporary.path()).filename().string();
        EXPECT_LE(name.size(), 255u) << length;
        EXPECT_EQ(fs::path(name).extension(), ".exr") << length;
        EXPECT_TRUE(temporaryNameParts(name).valid) << name;
        std::fputs("pixels", temporary.file());
        temporary.commit();
        EXPECT_EQ(readBytes(target), "pixels") << length;
    }
}

TEST(OutputFile, ShortenedStemIsNeverCutInsideAUtf8Character) {
    TempDir dir;
    // 2-byte characters in a 250-byte name: any cut at an odd offset would split one.
    std::string stem;
    while (stem.size() < 246) stem += "\xc3\xa9";
    const TemporaryOutput temporary(dir.file(stem + ".exr"));
    const std::string rest = temporaryNameParts(fs::path(temporary.path()).filename().string()).rest;
    ASSERT_GE(rest.size(), 4u);
    const std::string kept = rest.substr(0, rest.size() - 4);
    EXPECT_EQ(kept.size() % 2, 0u);
    EXPECT_EQ(stem.compare(0, kept.size(), kept), 0);
}

TEST(OutputFile, UncommittedTemporaryIsRemovedOnDestruction) {
    TempDir dir;
    writeBytes(dir.path() / "out.exr", "previous");
    {
        const TemporaryOutput temporary(dir.file("out.exr"));
        std::fputs("half an image", temporary.file());
    }
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"out.exr"});
    EXPECT_EQ(readBytes(dir.path() / "out.exr"), "previous");
}

TEST(OutputFile, ReopenPathNeverCreatesTheNameAgain) {
    TempDir dir;
    const TemporaryOutput temporary(dir.file("out.exr"));
    // What a signal handler on another thread does while a library is about to open the file.
    ASSERT_EQ(::unlink(temporary.path().c_str()), 0);
    std::FILE* reopened = std::fopen(temporary.reopenPath().c_str(), "wb");
    ASSERT_NE(reopened, nullptr);
    std::fputs("pixels", reopened);
    std::fclose(reopened);
    EXPECT_TRUE(filesIn(dir.path()).empty());
}

TEST(OutputFile, CreatesMissingFolders) {
    TempDir dir;
    writeFileAtomically(dir.file("a/b/stats.json"), "{}\n");
    EXPECT_EQ(readBytes(dir.path() / "a/b/stats.json"), "{}\n");
    EXPECT_EQ(filesIn(dir.path() / "a/b"), std::vector<std::string>{"stats.json"});
}

TEST(OutputFile, WriteFileAtomicallyReplacesTheOldFile) {
    TempDir dir;
    writeBytes(dir.path() / "stats.json", "old");
    writeFileAtomically(dir.file("stats.json"), "new");
    EXPECT_EQ(readBytes(dir.path() / "stats.json"), "new");
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"stats.json"});
}

TEST(OutputFile, FailuresNameTheTargetAndLeaveEverythingAsItWas) {
    TempDir dir;
    fs::create_directories(dir.path() / "folder.json/inside");
    writeBytes(dir.path() / "notes.txt", "notes");
    const auto before = filmcomp::testing::snapshot(dir.path());
    const std::pair<std::string, std::string> cases[] = {
        {dir.file("folder.json"), "Is a directory"},
        {dir.file("notes.txt/stats.json"), "Not a directory"},
        {"/proc/filmcomp-no-such-folder/stats.json", "No such file or directory"},
    };
    for (const auto& [target, why] : cases) {
        try {
            writeFileAtomically(target, "contents");
            ADD_FAILURE() << target << " was written";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()), "cannot write '" + target + "': " + why);
        }
    }
    EXPECT_TRUE(filmcomp::testing::damage(before, filmcomp::testing::snapshot(dir.path())).empty());
}

// Runs `body` in a child process and returns how it ended (waitpid status): signal handlers
// are process-wide, so they are installed only there. The child never returns into the tests.
int inChild(const std::function<void()>& body) {
    const pid_t child = ::fork();
    if (child == 0) {
        try {
            body();
        } catch (...) {
            ::_exit(5);
        }
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return status;
}

TEST(OutputFile, WriteErrorsThatShowOnlyAtTheEndKeepTheOldFile) {
    TempDir dir;
    writeBytes(dir.path() / "stats.json", "old");
    // A file size limit (as a full disk): the write goes to the buffer, its flush fails.
    const int status = inChild([&] {
        ::signal(SIGXFSZ, SIG_IGN);
        const rlimit limit{4096, 4096};
        ::setrlimit(RLIMIT_FSIZE, &limit);
        try {
            writeFileAtomically(dir.file("stats.json"), std::string(100000, 'x'));
        } catch (const Error& e) {
            const std::string expected = "cannot write '" + dir.file("stats.json") + "': File too large";
            ::_exit(e.what() == expected ? 0 : 2);
        }
        ::_exit(1);
    });
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "1: written anyway; 2: another message";
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"stats.json"});
    EXPECT_EQ(readBytes(dir.path() / "stats.json"), "old");
}

TEST(OutputFile, FailedCommitKeepsTheTargetAndRemovesTheTemporary) {
    TempDir dir;
    fs::create_directories(dir.path() / "folder/inside");
    {
        TemporaryOutput temporary(dir.file("out.exr"));
        // The target became a folder while the image was being written.
        fs::rename(dir.path() / "folder", dir.path() / "out.exr");
        EXPECT_THROW(temporary.commit(), Error);
    }
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"out.exr"});
    EXPECT_EQ(filesIn(dir.path() / "out.exr"), std::vector<std::string>{"inside"});
}

TEST(OutputFile, RemovesOnlyLeftoversOfDeadProcessesOfThisHost) {
    TempDir dir;
    const std::string host = thisHost();
    ASSERT_EQ(host.size(), 12u);
    const std::string otherHost = host == "000000000000" ? "111111111111" : "000000000000";
    const pid_t dead = deadPid();
    const std::string stale = leftoverName(host, dead, "out.exr");
    const std::vector<std::string> kept = {
        leftoverName(host, 1, "live.exr"),         // pid 1 is always alive
        leftoverName(otherHost, dead, "nfs.exr"),  // another host's: its pid means nothing here
        ".filmcomp-tmp-notes",                     // not in the format
        ".out.exr.tmp-" + std::to_string(dead) + "-1a2b.exr",  // an older filmcomp's name
        ".hidden",
        "out.exr",
    };
    writeBytes(dir.path() / stale, "stale");
    for (const std::string& name : kept) writeBytes(dir.path() / name, "keep");
    // Named like a stale leftover but not a file: never ours.
    fs::create_directories(dir.path() / leftoverName(host, dead, "folder.exr"));
    fs::create_symlink(dir.path() / "out.exr", dir.path() / leftoverName(host, dead, "link.exr"));

    writeFileAtomically(dir.file("stats.json"), "{}");

    std::vector<std::string> expected = kept;
    expected.push_back(leftoverName(host, dead, "folder.exr"));
    expected.push_back(leftoverName(host, dead, "link.exr"));
    expected.push_back("stats.json");
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(filesIn(dir.path()), expected);
}

TEST(OutputFile, RemovesStaleLeftoversOnlyInItsOwnFolder) {
    TempDir dir;
    const std::string stale = leftoverName(thisHost(), deadPid(), "out.exr");
    writeBytes(dir.path() / stale, "stale");
    fs::create_directories(dir.path() / "renders");
    writeFileAtomically(dir.file("renders/out.exr"), "image");
    EXPECT_TRUE(fs::exists(dir.path() / stale));
    writeFileAtomically(dir.file("out.exr"), "image");
    EXPECT_FALSE(fs::exists(dir.path() / stale));
}

TEST(OutputFile, SignalRemovesTemporariesInFlightAndEndsTheProcessByIt) {
    for (int number : {SIGINT, SIGTERM, SIGHUP}) {
        TempDir dir;
        writeBytes(dir.path() / "out.exr", "previous");
        const int status = inChild([&] {
            ::signal(number, SIG_DFL);
            filmcomp::removeTemporaryOutputsOnSignal();
            TemporaryOutput first(dir.file("out.exr"));
            TemporaryOutput second(dir.file("sub/stats.json"));
            std::fputs("half an image", first.file());
            std::fflush(first.file());
            // Relative paths are recorded absolute: a change of folder does not matter.
            if (::chdir("/") != 0) ::_exit(3);
            ::raise(number);
            ::_exit(4);  // not reached: the signal ends the process
        });
        ASSERT_TRUE(WIFSIGNALED(status)) << "signal " << number << ", status " << status;
        EXPECT_EQ(WTERMSIG(status), number);
        EXPECT_EQ(filesIn(dir.path()), (std::vector<std::string>{"out.exr", "sub"}));
        EXPECT_TRUE(filesIn(dir.path() / "sub").empty());
        EXPECT_EQ(readBytes(dir.path() / "out.exr"), "previous");
    }
}

TEST(OutputFile, SignalAfterCommitRemovesNothing) {
    TempDir dir;
    const int status = inChild([&] {
        ::signal(SIGTERM, SIG_DFL);
        filmcomp::removeTemporaryOutputsOnSignal();
        TemporaryOutput temporary(dir.file("out.exr"));
        std::fputs("complete", temporary.file());
        temporary.commit();
        ::raise(SIGTERM);
    });
    ASSERT_TRUE(WIFSIGNALED(status));
    EXPECT_EQ(readBytes(dir.path() / "out.exr"), "complete");
}

TEST(OutputFile, IgnoredSignalsStayIgnored) {
    // nohup's SIGHUP: a farm job started that way must survive its terminal closing.
    const int status = inChild([] {
        ::signal(SIGHUP, SIG_IGN);
        filmcomp::removeTemporaryOutputsOnSignal();
        ::raise(SIGHUP);
        ::_exit(7);
    });
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 7);
}

// Write's files through the engine: a tiny graph, rendered once per call.
void renderTo(const std::string& file, bool timestamps = false) {
    GraphBuilder g;
    g.add("c", "Checkerboard", {{"size", Value(Value::List{40, 24})}, {"square", 8}});
    g.add("out", "Write", {{"in", "c"}, {"file", file}});
    RenderOptions options;
    options.settings.fileTimestamps = timestamps;
    Engine(g.build(), options).renderOutputs();
}

std::string dateTimeOf(const std::string& file) {
    auto in = OIIO::ImageInput::open(file);
    EXPECT_TRUE(in) << OIIO::geterror();
    return in ? in->spec().get_string_attribute("DateTime") : "";
}

TEST(OutputFile, ExrAndTiffAreByteIdenticalFromRenderToRender) {
    TempDir dir;
    const std::vector<std::string> names = {"out.exr", "out.tif", "out.png"};
    std::vector<std::string> first;
    for (const std::string& name : names) {
        renderTo(dir.file(name));
        first.push_back(readBytes(dir.path() / name));
    }
    // A stamp of the time of writing has a resolution of one second.
    ::sleep(1);
    for (size_t i = 0; i < names.size(); ++i) {
        renderTo(dir.file(names[i]));
        EXPECT_EQ(readBytes(dir.path() / names[i]), first[i]) << names[i];
        EXPECT_EQ(dateTimeOf(dir.file(names[i])), "") << names[i];
    }
}

TEST(OutputFile, FileTimestampsPutTheWriteTimeIn) {
    TempDir dir;
    for (const char* name : {"out.exr", "out.tif"}) {
        const std::time_t before = std::time(nullptr);
        renderTo(dir.file(name), true);
        const std::time_t after = std::time(nullptr);
        const std::string stamp = dateTimeOf(dir.file(name));
        std::tm parsed{};
        ASSERT_NE(strptime(stamp.c_str(), "%Y:%m:%d %H:%M:%S", &parsed), nullptr) << name << ": '" << stamp << "'";
        parsed.tm_isdst = -1;
        const std::time_t written = std::mktime(&parsed);  // the stamp is local time
        EXPECT_GE(written, before) << name;
        EXPECT_LE(written, after) << name;
    }
    // EXR says which local time: UTC = local + utcOffset.
    auto in = OIIO::ImageInput::open(dir.file("out.exr"));
    ASSERT_TRUE(in);
    const std::time_t now = std::time(nullptr);
    std::tm local{};
    localtime_r(&now, &local);
    EXPECT_EQ(in->spec().get_float_attribute("utcOffset", 12345.0f), float(-local.tm_gmtoff));
}

TEST(OutputFile, WriteNamesTheFileItWrites) {
    const auto graph = filmcomp::testing::sceneFromText(R"(filmcomp: 1
nodes:
  - {id: c, type: Constant, size: [4, 4]}
  - {id: out, type: Write, in: c, file: renders/out.exr}
)", "/shots/a").graph;
    const auto& write = *graph->entry(size_t(graph->find("out"))).node;
    EXPECT_EQ(write.filesWritten(), std::vector<std::string>{"/shots/a/renders/out.exr"});
    EXPECT_TRUE(graph->entry(size_t(graph->find("c"))).node->filesWritten().empty());
}

}  // namespace
