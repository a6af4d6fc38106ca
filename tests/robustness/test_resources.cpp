// Red team, resources (issue 9): scene "files" that never end or never open, images too large to
// allocate, graphs too deep to recurse through, too few file descriptors, too little memory.
// Each case must end in time with exit 0 or one clean error line, never a crash, and leave the
// folder as it was (the pre-existing out.exr, the scene) unless the render was meant to succeed.
#include "tests/robustness/robustness_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cctype>
#include <limits>
#include <string>
#include <vector>

#include <sys/stat.h>

namespace {

using filmcomp::testing::CliResult;
using filmcomp::testing::readBytes;
using filmcomp::testing::writeExr;
using namespace filmcomp::testing::robustness;

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Constant -> Grade x depth -> Write, one node a line (the 100000-node text is ~5 MB), made once
// per process for each depth.
const std::string& gradeChain(int depth) {
    static std::map<int, std::string> made;
    auto it = made.find(depth);
    if (it != made.end()) return it->second;
    std::string t = sceneHeader() + "  - {id: g0, type: Constant, size: [4, 4], color: [0.5, 0.5, 0.5, 1]}\n";
    t.reserve(size_t(depth) * 52);
    for (int i = 1; i <= depth; ++i)
        t += "  - {id: g" + std::to_string(i) + ", type: Grade, in: g" + std::to_string(i - 1) + ", gain: 1}\n";
    t += "  - {id: out, type: Write, in: g" + std::to_string(depth) + ", file: out.exr}\n";
    return made.emplace(depth, std::move(t)).first->second;
}

// Renders (exit 0) or refuses cleanly (exit 1, one line containing `substrings`): never a
// stack overflow.
void expectChainOutcome(int depth, const std::string& options, const std::vector<std::string>& substrings) {
    RobustFolder f;
    f.scene(gradeChain(depth));
    const CliResult r = f.run("render scene.yaml --quiet" + options, 60);
    EXPECT_TRUE(succeededOrCleanFailure(r, substrings));
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

// --- Scene files that are not files ------------------------------------------------------

TEST(RobustResources, DevZeroAsScene) {
    RobustFolder f;
    const CliResult r = f.run("render /dev/zero", 10);
    EXPECT_TRUE(cleanFailure(r, {"/dev/zero", "not a regular file"}));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, DevUrandomAsScene) {
    RobustFolder f;
    const CliResult r = f.run("render /dev/urandom", 10);
    EXPECT_TRUE(cleanFailure(r, {"/dev/urandom", "not a regular file"}));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, DevNullAndSymlinkToDevZeroAsScene) {
    RobustFolder f;
    fs::create_symlink("/dev/zero", f.path("zero.yaml"));
    for (const char* scene : {"/dev/null", "zero.yaml"}) {
        SCOPED_TRACE(scene);
        const CliResult r = f.run(std::string("validate ") + scene, 10);
        EXPECT_TRUE(cleanFailure(r, {scene, "not a regular file"}));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustResources, FifoAsSceneDoesNotBlock) {
    // Nobody ever writes to it: opening it for reading would wait forever.
    RobustFolder f;
    ASSERT_EQ(::mkfifo(f.path("pipe.yaml").c_str(), 0644), 0);
    const CliResult r = f.run("render pipe.yaml", 5);
    EXPECT_TRUE(cleanFailure(r, {"pipe.yaml", "not a regular file"}));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, SymlinkToARegularSceneStillWorks) {
    // The regular-file check follows links: a linked scene is a scene.
    RobustFolder f;
    f.scene(constantScene(), "real.yaml");
    fs::create_symlink("real.yaml", f.path("scene.yaml"));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

TEST(RobustResources, SceneLargerThan64MiB) {
    // A valid scene followed by a sparse hole: 64 MiB + 1 byte on disk costs nothing.
    RobustFolder f;
    f.scene(constantScene() + "# ");
    fs::resize_file(f.path("scene.yaml"), (64u << 20) + 1);
    const CliResult r = f.run("render scene.yaml", 20);
    EXPECT_TRUE(cleanFailure(r, {"scene.yaml", "larger than"}));
    EXPECT_TRUE(f.untouched());
}

// --- Images too large to allocate ---------------------------------------------------------

std::string hugeConstantScene() {
    return sceneHeader() + "  - {id: big, type: Constant, size: [65536, 65536]}\n" +
           "  - {id: out, type: Write, in: big, file: out.exr}\n";
}

TEST(RobustResources, HugeConstantIsOverThePixelLimit) {
    RobustFolder f;
    f.scene(hugeConstantScene());
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, {"node 'big'", "pixels", "over the limit"}));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, ValidateFindsTheHugeConstant) {
    RobustFolder f;
    f.scene(hugeConstantScene());
    const CliResult r = f.run("validate scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, {"node 'big'", "pixels", "over the limit"}));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, MergeOfTwoDistantPixelsIsOverThePixelLimit) {
    // Two 1x1 images whose data windows lie 60000 px apart: their union is 3.6e9 pixels.
    // (No node can move a data window outside its frame, so the offsets come from the files.)
    RobustFolder f;
    auto pixelAt = [&](const std::string& name, int x, int y) {
        OIIO::ImageSpec spec(1, 1, 4, OIIO::TypeDesc::FLOAT);
        spec.x = x;
        spec.y = y;
        spec.full_x = spec.full_y = 0;
        spec.full_width = spec.full_height = 1;
        spec.channelnames = {"R", "G", "B", "A"};
        spec.alpha_channel = 3;
        OIIO::ImageBuf buf(spec);
        OIIO::ImageBufAlgo::fill(buf, {0.5f, 0.5f, 0.5f, 1.f});
        ASSERT_TRUE(buf.write(f.path(name).string())) << buf.geterror();
    };
    pixelAt("near.exr", 0, 0);
    pixelAt("far.exr", 60000, 60000);
    f.scene(sceneHeader() +
            "  - {id: a, type: Read, file: near.exr}\n"
            "  - {id: b, type: Read, file: far.exr}\n"
            "  - {id: m, type: Merge, in: a, b: b, operation: over}\n"
            "  - {id: out, type: Write, in: m, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml", 30);
    EXPECT_TRUE(cleanFailure(r, "over the limit"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustResources, LowVirtualMemoryLimit) {
    if (kAsanBuild) GTEST_SKIP() << "AddressSanitizer needs far more virtual memory than ulimit -v allows";
    // 20000 x 20000 RGBA float is 6.4 GB: under a 2 GB address space the render must fail with
    // one line about memory or the pixel limit, not a bare std::bad_alloc.
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: big, type: Constant, size: [20000, 20000]}\n" +
            "  - {id: out, type: Write, in: big, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml --quiet", 60, "ulimit -v 2097152 &&");
    EXPECT_TRUE(cleanFailure(r, std::vector<std::string>{}));
    const std::string said = lower(r.out);
    EXPECT_TRUE(said.find("memory") != std::string::npos || said.find("pixel") != std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("bad_alloc"), std::string::npos) << r.out;
    EXPECT_TRUE(f.untouched());
}

// --- Deep graphs --------------------------------------------------------------------------

TEST(RobustResources, ChainOf3000Grades) { expectChainOutcome(3000, "", {}); }
TEST(RobustResources, ChainOf3000GradesOneThread) { expectChainOutcome(3000, " --threads 1", {}); }
TEST(RobustResources, ChainOf100000Grades) { expectChainOutcome(100000, "", {"nodes deep"}); }
TEST(RobustResources, ChainOf100000GradesOneThread) { expectChainOutcome(100000, " --threads 1", {"nodes deep"}); }

// --- File descriptors, threads --------------------------------------------------------------

TEST(RobustResources, ThreeHundredReadsWithSixtyFourDescriptors) {
    // 300 Reads of one file merged pairwise (a tree of 299 Merges) into one Write.
    RobustFolder f;
    std::string text = sceneHeader();
    std::vector<std::string> level;
    for (int i = 0; i < 300; ++i) {
        text += "  - {id: r" + std::to_string(i) + ", type: Read, file: plate.exr}\n";
        level.push_back("r" + std::to_string(i));
    }
    int merges = 0;
    while (level.size() > 1) {
        std::vector<std::string> next;
        for (size_t i = 0; i + 1 < level.size(); i += 2) {
            const std::string id = "m" + std::to_string(merges++);
            text += "  - {id: " + id + ", type: Merge, in: " + level[i] + ", b: " + level[i + 1] + ", operation: plus}\n";
            next.push_back(id);
        }
        if (level.size() % 2) next.push_back(level.back());
        level = next;
    }
    text += "  - {id: out, type: Write, in: " + level[0] + ", file: out.exr}\n";
    f.scene(text);
    const CliResult r = f.run("render scene.yaml --quiet", 60, "ulimit -n 64 &&");
    EXPECT_EQ(r.out.find("is not an OpenEXR file"), std::string::npos) << r.out;
    EXPECT_TRUE(succeededOrCleanFailure(r, {"too many open files"}));
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

TEST(RobustResources, MostThreadsAllowed) {
    RobustFolder f;
    f.scene(constantScene("  - {id: g, type: Grade, in: c, gain: 2}\n"));
    const CliResult r = f.run("render scene.yaml --threads 1024 --tile-size 8", 30);
    EXPECT_TRUE(succeededOrCleanFailure(r));
    EXPECT_TRUE(f.untouchedUnlessSucceeded(r));
}

// --- Warnings -----------------------------------------------------------------------------

TEST(RobustResources, QuietStillPrintsDataWarnings) {
    // --quiet silences progress, not data problems (as NonFiniteInputWarnsButRenders).
    RobustFolder f;
    writeExr(f.path("nan.exr").string(), 8, 8, {"R", "G", "B"}, [](int x, int y, int c) {
        if (x == 2 && y == 3) return std::numeric_limits<float>::quiet_NaN();
        if (x == 5 && y == 5 && c == 0) return std::numeric_limits<float>::infinity();
        return 0.5f;
    });
    f.scene(sceneHeader() +
            "  - {id: plate, type: Read, file: nan.exr}\n"
            "  - {id: film, type: ToFilmSpace, in: plate}\n  - {id: blur, type: Defocus, in: film, size: 5}\n"
            "  - {id: back, type: FromFilmSpace, in: blur}\n  - {id: out, type: Write, in: back, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml --quiet");
    EXPECT_TRUE(succeeded(r));
    EXPECT_NE(r.out.find("warning:"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("NaN"), std::string::npos) << r.out;
    EXPECT_TRUE(f.untouched({"work/out.exr"}));
}

}  // namespace
