// Bad input never crashes and never loses data: every scene of tests/bad_scenes/ is rendered by
// the real command line, in a folder holding good, broken and pre-existing files, and must give
// a one-line error (with file:line:column where a position applies), exit status 1, no signal,
// and leave every file of the folder exactly as it was.
//
// A corpus file starts with two comment lines:
//   # expect: <a substring of the error message>
//   # at: LINE:COLUMN      (or "# at: none" when the error has no position in the scene)
// Relative paths in the scenes name the fixtures made by makeFixtures() below.
#include "tests/cli_harness.h"
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using filmcomp::testing::CliResult;
using filmcomp::testing::readBytes;
using filmcomp::testing::runCli;
using filmcomp::testing::snapshot;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeBytes;
using filmcomp::testing::writeExr;
using ::testing::HasSubstr;

namespace {

const fs::path kCorpus = fs::path(FILMCOMP_SOURCE_DIR) / "tests" / "bad_scenes";

// The EXR with its data window header field replaced (OpenEXR stores box2i as 4 little-endian
// int32 after "dataWindow\0box2i\0" and the 4-byte attribute size).
std::string withDataWindow(std::string exr, int x0, int y0, int x1, int y1) {
    const std::string key("dataWindow\0box2i\0", 17);
    const size_t at = exr.find(key);
    if (at == std::string::npos) throw std::runtime_error("no dataWindow attribute");
    const int32_t box[4] = {x0, y0, x1, y1};
    std::memcpy(&exr[at + key.size() + 4], box, sizeof box);
    return exr;
}

// The files the corpus refers to, made fresh in each test folder.
void makeFixtures(const fs::path& dir) {
    auto file = [&](const char* name) { return (dir / name).string(); };
    writeExr(file("plate.exr"), 16, 16, {"R", "G", "B"}, [](int x, int y, int c) { return 0.1f * float((x + y + c) % 7); });
    writeExr(file("depth.exr"), 16, 16, {"Z"}, [](int x, int, int) { return 1.f + float(x); });
    writeExr(file("zonly.exr"), 16, 16, {"Z"}, [](int, int y, int) { return 2.f + float(y); });
    writeExr(file("black_mask.exr"), 16, 16, {"R"}, [](int, int, int) { return 0.f; });
    {
        // Depth with a data window smaller than the plate's.
        OIIO::ImageSpec spec(8, 8, 1, OIIO::TypeDesc::FLOAT);
        spec.x = spec.y = 4;
        spec.full_x = spec.full_y = 0;
        spec.full_width = spec.full_height = 16;
        spec.channelnames = {"Z"};
        OIIO::ImageBuf buf(spec);
        OIIO::ImageBufAlgo::fill(buf, {3.f});
        if (!buf.write(file("depth_small.exr"))) throw std::runtime_error(buf.geterror());
    }
    {
        // Uncompressed noise, cut after 60 %: the header reads, the pixels do not.
        OIIO::ImageSpec spec(64, 64, 3, OIIO::TypeDesc::FLOAT);
        spec.attribute("compression", "none");
        OIIO::ImageBuf buf(spec);
        OIIO::ImageBufAlgo::noise(buf, "uniform", 0.f, 1.f, true, 7);
        if (!buf.write(file("full.exr"))) throw std::runtime_error(buf.geterror());
        const std::string full = readBytes(file("full.exr"));
        fs::remove(file("full.exr"));
        writeBytes(file("truncated.exr"), full.substr(0, full.size() * 6 / 10));
    }
    const std::string plateBytes = readBytes(file("plate.exr"));
    writeBytes(file("truncated_header.exr"), plateBytes.substr(0, 40));
    std::string garbage = "v/1\x01";
    for (int i = 0; i < 2000; ++i) garbage += char((i * 131 + 7) % 251);
    writeBytes(file("corrupt.exr"), garbage);
    writeBytes(file("empty.exr"), "");
    writeBytes(file("text.exr"), "this is not an image\n");
    writeBytes(file("huge_window.exr"), withDataWindow(plateBytes, 0, 0, 999999, 999999));
    writeBytes(file("notes.txt"), "a regular file, not a folder\n");
    fs::create_directory(dir / "a_directory.exr");
    // The previous render's result, which no failed render may touch.
    writeBytes(file("out.exr"), plateBytes);
}

// The fixtures are made once per process and copied into each test's folder.
void copyFixtures(const fs::path& dir) {
    static TempDir pristine;
    static const bool made = (makeFixtures(pristine.path()), true);
    (void)made;
    fs::copy(pristine.path(), dir, fs::copy_options::recursive);
}

struct Expectation {
    std::string expect;
    int line = 0, column = 0;  // 0: no position
};

Expectation readExpectation(const fs::path& scene) {
    std::ifstream in(scene, std::ios::binary);
    std::string first, second;
    std::getline(in, first);
    std::getline(in, second);
    Expectation e;
    const std::string expectTag = "# expect: ", atTag = "# at: ";
    if (first.rfind(expectTag, 0) != 0) throw std::runtime_error(scene.string() + ": first line must be '# expect: ...'");
    if (second.rfind(atTag, 0) != 0) throw std::runtime_error(scene.string() + ": second line must be '# at: L:C' or '# at: none'");
    e.expect = first.substr(expectTag.size());
    const std::string at = second.substr(atTag.size());
    if (at != "none" && std::sscanf(at.c_str(), "%d:%d", &e.line, &e.column) != 2)
        throw std::runtime_error(scene.string() + ": bad '# at:' line");
    return e;
}

std::vector<std::string> corpus() {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(kCorpus))
        if (e.path().extension() == ".yaml") names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// One corpus scene rendered in a fresh folder of fixtures: what the CLI said, and every way the
// folder differs afterwards (a file removed, changed or left behind).
struct SceneRun {
    CliResult cli;
    std::vector<std::string> damage;
};

SceneRun renderInFreshFolder(const std::string& name, const fs::path& dir) {
    copyFixtures(dir);
    fs::copy_file(kCorpus / name, dir / name);
    const auto before = snapshot(dir);
    SceneRun run;
    run.cli = runCli(dir, "render " + name);
    run.damage = filmcomp::testing::damage(before, snapshot(dir));
    return run;
}

class BadScene : public ::testing::TestWithParam<std::string> {
protected:
    // Starting the CLI costs ~0.2 s (dynamic linking of OpenImageIO's dependencies), so the first
    // test renders every corpus scene selected to run, a few at a time, and each test then checks
    // its own result.
    static const SceneRun& result(const std::string& name) {
        static std::map<std::string, SceneRun> results = renderSelectedScenes();
        auto it = results.find(name);
        if (it == results.end()) it = results.emplace(name, renderInFreshFolder(name, TempDir().path())).first;
        return it->second;
    }

private:
    static std::map<std::string, SceneRun> renderSelectedScenes() {
        std::vector<std::string> names;
        const ::testing::UnitTest& unit = *::testing::UnitTest::GetInstance();
        for (int i = 0; i < unit.total_test_suite_count(); ++i) {
            const ::testing::TestSuite& suite = *unit.GetTestSuite(i);
            if (std::string(suite.name()) != "Corpus/BadScene") continue;
            for (int j = 0; j < suite.total_test_count(); ++j) {
                const ::testing::TestInfo& test = *suite.GetTestInfo(j);
                if (!test.should_run() || !test.value_param()) continue;
                std::string param = test.value_param();  // printed with quotes
                if (param.size() >= 2 && param.front() == '"') param = param.substr(1, param.size() - 2);
                names.push_back(param);
            }
        }
        copyFixtures(TempDir().path());  // makes the pristine fixtures once, before the threads
        std::vector<std::unique_ptr<TempDir>> dirs;
        for (size_t i = 0; i < names.size(); ++i) dirs.push_back(std::make_unique<TempDir>());
        std::vector<SceneRun> runs(names.size());
        std::atomic<size_t> next{0};
        std::vector<std::thread> workers;
        for (int w = 0; w < 4; ++w)
            workers.emplace_back([&] {
                for (size_t i; (i = next++) < names.size();) runs[i] = renderInFreshFolder(names[i], dirs[i]->path());
            });
        for (std::thread& t : workers) t.join();
        std::map<std::string, SceneRun> out;
        for (size_t i = 0; i < names.size(); ++i) out.emplace(names[i], std::move(runs[i]));
        return out;
    }
};

TEST_P(BadScene, FailsCleanlyAndTouchesNothing) {
    const std::string name = GetParam();
    const Expectation expected = readExpectation(kCorpus / name);
    const SceneRun& run = result(name);
    const CliResult& r = run.cli;
    // FILMCOMP_SHOW_ERRORS=1: print what each scene says, to write a new corpus file's header.
    if (std::getenv("FILMCOMP_SHOW_ERRORS")) std::printf("%s -> %s", name.c_str(), r.out.c_str());

    EXPECT_FALSE(r.signalled) << "crashed:\n" << r.out;
    EXPECT_FALSE(r.timedOut) << "hung:\n" << r.out;
    EXPECT_EQ(r.status, 1) << r.out;
    // One line: "filmcomp: error: FILE:LINE:COLUMN: ...".
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_THAT(r.out, ::testing::StartsWith("filmcomp: error: "));
    // Plain text: no control characters but the final newline.
    EXPECT_EQ(std::count_if(r.out.begin(), r.out.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20 && c != '\n'; }), 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr(expected.expect));
    if (expected.line > 0) {
        EXPECT_THAT(r.out, HasSubstr(name + ":" + std::to_string(expected.line) + ":" + std::to_string(expected.column) + ": "));
    }
    // Nothing lost, nothing half-written: the folder is exactly as before.
    for (const std::string& d : run.damage) ADD_FAILURE() << d;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadScene, ::testing::ValuesIn(corpus()), [](const auto& info) {
    std::string id = fs::path(info.param).stem().string();
    for (char& c : id)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return "scene_" + id;
});

TEST(BadScenes, CorpusHasAtLeastFortyScenes) { EXPECT_GE(corpus().size(), 40u); }

TEST(BadScenes, SceneThatIsNotAFile) {
    TempDir dir;
    fs::create_directory(dir.path() / "scene.yaml");
    for (const char* scene : {"scene.yaml", "missing.yaml", "/proc/self/no-such-scene.yaml"}) {
        const CliResult r = runCli(dir.path(), std::string("render ") + scene);
        EXPECT_EQ(r.status, 1) << scene << ": " << r.out;
        EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
        EXPECT_THAT(r.out, HasSubstr(scene));
    }
}

TEST(BadScenes, FailedRenderKeepsEveryEarlierOutput) {
    // Two outputs, the second one impossible: the first may be written, but the file it
    // replaces is replaced whole (never half-written) and nothing else is touched.
    TempDir dir;
    copyFixtures(dir.path());
    const std::string scene =
        "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: plate.exr}\n"
        "  - {id: bright, type: Grade, in: plate, gain: 2}\n"
        "  - {id: good, type: Write, in: bright, file: good.exr}\n"
        "  - {id: bad, type: Write, in: bright, file: notes.txt/bad.exr}\n";
    writeBytes(dir.path() / "two.yaml", scene);
    const CliResult r = runCli(dir.path(), "render two.yaml");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr("two.yaml:6:46: node 'bad': cannot write"));
    EXPECT_EQ(readBytes(dir.path() / "out.exr"), readBytes(dir.path() / "plate.exr"));
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary file left: " << e.path();
}

TEST(BadScenes, NonFiniteInputWarnsButRenders) {
    // NaN and Inf pixels are data problems, not errors: the render succeeds and says how many
    // values it replaced.
    TempDir dir;
    writeExr(dir.file("nan.exr"), 8, 8, {"R", "G", "B"}, [](int x, int y, int c) {
        if (x == 2 && y == 3) return std::numeric_limits<float>::quiet_NaN();
        if (x == 5 && y == 5 && c == 0) return std::numeric_limits<float>::infinity();
        return 0.5f;
    });
    writeBytes(dir.path() / "s.yaml",
               "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: nan.exr}\n"
               "  - {id: film, type: ToFilmSpace, in: plate}\n  - {id: blur, type: Defocus, in: film, size: 5}\n"
               "  - {id: back, type: FromFilmSpace, in: blur}\n  - {id: out, type: Write, in: back, file: out.exr}\n");
    const CliResult r = runCli(dir.path(), "render s.yaml --stats stats.json");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("warning: node 'film'"));
    EXPECT_THAT(r.out, HasSubstr("3 NaN"));
    EXPECT_THAT(r.out, HasSubstr("1 infinite"));
    EXPECT_THAT(readBytes(dir.path() / "stats.json"), HasSubstr("NaN"));
}

}  // namespace
