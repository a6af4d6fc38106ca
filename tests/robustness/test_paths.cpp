// Red team, paths (issue 9): file names with NUL bytes, outputs that would overwrite the render's
// own inputs or each other (also through `..` and symlinks), --stats targets, and the odd paths a
// scene may hold. A refused render writes nothing anywhere: the snapshots cover the folder above
// the scene's too, so a path escaping through `..` is caught.
#include "tests/robustness/robustness_util.h"

#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

namespace {

using filmcomp::testing::CliResult;
using filmcomp::testing::readBytes;
using filmcomp::testing::shellQuote;
using filmcomp::testing::writeBytes;
using filmcomp::testing::writeExr;
using namespace filmcomp::testing::robustness;

// Read plate.exr -> Grade -> Write out.exr.
std::string plateScene(const std::string& output = "out.exr") {
    return sceneHeader() +
           "  - {id: plate, type: Read, file: plate.exr}\n"
           "  - {id: g, type: Grade, in: plate, gain: 2}\n"
           "  - {id: out, type: Write, in: g, file: " + output + "}\n";
}

// A Constant written to `file` (YAML text: quote it yourself when needed).
std::string writeScene(const std::string& file) {
    return sceneHeader() + "  - {id: c, type: Constant, size: [4, 4]}\n  - {id: out, type: Write, in: c, file: " + file +
           "}\n";
}

// An image file OpenImageIO can read, of the given size.
::testing::AssertionResult readableImage(const fs::path& p, int width, int height) {
    OIIO::ImageBuf buf(p.string());
    if (!buf.init_spec(p.string(), 0, 0)) return ::testing::AssertionFailure() << p << ": " << buf.geterror();
    if (buf.spec().width != width || buf.spec().height != height)
        return ::testing::AssertionFailure() << p << " is " << buf.spec().width << "x" << buf.spec().height;
    return ::testing::AssertionSuccess();
}

// --- NUL bytes ----------------------------------------------------------------------------

TEST(RobustPaths, NulInWritePath) {
    RobustFolder f;
    f.scene(writeScene("\"sub/a\\0.png\""));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "NUL"));
    EXPECT_TRUE(f.untouched());  // neither sub/a nor sub/a.png nor a temporary
}

TEST(RobustPaths, NulInWritePathHidingAnEscape) {
    // Cut at the NUL this is sub/safe.exr; with the NUL dropped it climbs out of the scene folder.
    RobustFolder f;
    f.scene(writeScene("\"sub/safe.exr\\0/../../escaped.exr\""));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "NUL"));
    EXPECT_TRUE(f.untouched());  // ROOT, the scene folder's parent, too
    EXPECT_FALSE(fs::exists(f.root().parent_path() / "escaped.exr"));
}

TEST(RobustPaths, NulInReadPath) {
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: plate, type: Read, file: \"plate.exr\\0.png\"}\n" +
            "  - {id: out, type: Write, in: plate, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "NUL"));
    EXPECT_TRUE(f.untouched());
}

// --- --stats onto files of the render -----------------------------------------------------

void expectStatsRefused(RobustFolder& f, const std::string& statsPath) {
    SCOPED_TRACE("--stats " + statsPath);
    const CliResult r = f.run("render scene.yaml --stats " + shellQuote(statsPath));
    EXPECT_TRUE(cleanFailure(r, {"--stats", "would overwrite"}));
    EXPECT_TRUE(f.untouched());  // the input, the scene and the previous out.exr byte-identical
}

TEST(RobustPaths, StatsOntoTheInputImage) {
    RobustFolder f;
    f.scene(plateScene());
    expectStatsRefused(f, "plate.exr");
}

TEST(RobustPaths, StatsOntoTheScene) {
    RobustFolder f;
    f.scene(plateScene());
    expectStatsRefused(f, "scene.yaml");
}

TEST(RobustPaths, StatsOntoTheWriteTarget) {
    RobustFolder f;
    f.scene(plateScene());
    expectStatsRefused(f, "out.exr");
}

TEST(RobustPaths, StatsOntoTheInputThroughDotDot) {
    RobustFolder f;
    f.scene(plateScene());
    expectStatsRefused(f, "./sub/../plate.exr");
    expectStatsRefused(f, f.path("plate.exr").string());  // absolute
}

TEST(RobustPaths, StatsOntoTheInputThroughASymlink) {
    RobustFolder f;
    f.scene(plateScene());
    fs::create_symlink("plate.exr", f.path("stats.json"));
    fs::create_directory_symlink(".", f.path("here"));
    expectStatsRefused(f, "stats.json");
    expectStatsRefused(f, "here/out.exr");
}

// --- --stats files ------------------------------------------------------------------------

TEST(RobustPaths, StatsOfAGoodRenderIsValidJson) {
    RobustFolder f;
    f.scene(plateScene());
    const CliResult r = f.run("render scene.yaml --stats stats.json");
    EXPECT_TRUE(succeeded(r));
    const std::string json = readBytes(f.path("stats.json"));
    EXPECT_TRUE(isValidJson(json)) << json;
    for (const char* id : {"\"plate\"", "\"g\"", "\"out\"", "\"nodes\"", "\"seconds\""})
        EXPECT_NE(json.find(id), std::string::npos) << id << " missing from " << json;
    EXPECT_TRUE(f.untouched({"work/out.exr", "work/stats.json"}));
}

TEST(RobustPaths, StatsOfAFailingRenderIsWholeOrAbsent) {
    // The Read's header is fine (so validation passes) but its pixels are cut off: the render
    // fails midway. stats.json may then exist, but whole; nothing else appears.
    RobustFolder f;
    {
        OIIO::ImageSpec spec(64, 64, 3, OIIO::TypeDesc::FLOAT);
        spec.attribute("compression", "none");
        OIIO::ImageBuf buf(spec);
        const std::string full = f.path("full.exr").string();
        ASSERT_TRUE(buf.write(full)) << buf.geterror();
        const std::string bytes = readBytes(full);
        fs::remove(full);
        writeBytes(f.path("cut.exr"), bytes.substr(0, bytes.size() * 6 / 10));
    }
    f.scene(sceneHeader() + "  - {id: plate, type: Read, file: cut.exr}\n" +
            "  - {id: out, type: Write, in: plate, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml --stats stats.json");
    EXPECT_TRUE(cleanFailure(r, "node 'plate'"));
    if (fs::exists(f.path("stats.json"))) {
        EXPECT_TRUE(isValidJson(readBytes(f.path("stats.json"))));
    }
    EXPECT_TRUE(f.untouched({"work/stats.json"}));
}

TEST(RobustPaths, StatsIntoAMissingFolderCreatesIt) {
    RobustFolder f;
    f.scene(plateScene());
    const CliResult r = f.run("render scene.yaml --stats reports/today/stats.json");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(isValidJson(readBytes(f.path("reports/today/stats.json"))));
    EXPECT_TRUE(f.untouched({"work/out.exr", "work/reports"}));
}

TEST(RobustPaths, StatsOntoADirectory) {
    RobustFolder f;
    f.scene(plateScene());
    fs::create_directory(f.path("statsdir"));
    f.write("statsdir/keep.txt", "keep\n");
    const CliResult r = f.run("render scene.yaml --stats statsdir");
    EXPECT_TRUE(cleanFailure(r, "statsdir"));
    EXPECT_TRUE(fs::is_directory(f.path("statsdir")));
    EXPECT_TRUE(f.untouched({"work/out.exr"}));  // the render may have been written before
}

// --- Outputs onto each other and onto inputs ----------------------------------------------

TEST(RobustPaths, TwoWritesToOneFileThroughDotDot) {
    for (const std::string& second : {std::string("./sub/../out.exr"), std::string("out.exr")}) {
        SCOPED_TRACE(second);
        RobustFolder f;
        f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4]}\n" +
                "  - {id: w1, type: Write, in: c, file: out.exr}\n" +
                "  - {id: w2, type: Write, in: c, file: " + second + "}\n");
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "both write"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustPaths, TwoWritesToOneFileThroughASymlinkedFolder) {
    RobustFolder f;
    fs::create_directory_symlink("sub", f.path("linked"));
    f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4]}\n" +
            "  - {id: w1, type: Write, in: c, file: sub/x.exr}\n" +
            "  - {id: w2, type: Write, in: c, file: linked/x.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "both write"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustPaths, TwoWritesToOneFileThroughAnAbsolutePath) {
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: c, type: Constant, size: [4, 4]}\n" +
            "  - {id: w1, type: Write, in: c, file: out.exr}\n" +
            "  - {id: w2, type: Write, in: c, file: \"" + f.path("out.exr").string() + "\"}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "both write"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustPaths, WriteOntoAFileTheGraphReads) {
    for (const std::string& target : {std::string("plate.exr"), std::string("./sub/../plate.exr")}) {
        SCOPED_TRACE(target);
        RobustFolder f;
        f.scene(plateScene(target));
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "reads"));
        EXPECT_TRUE(f.untouched());  // plate.exr byte-identical
    }
}

TEST(RobustPaths, InputAlreadyInFilmSpace) {
    RobustFolder f;
    writeExr(f.path("film.exr").string(), 8, 8, {"R", "G", "B", "film.L"}, [](int, int, int) { return 0.5f; });
    f.scene(sceneHeader() +
            "  - {id: plate, type: Read, file: film.exr}\n"
            "  - {id: film, type: ToFilmSpace, in: plate}\n"
            "  - {id: back, type: FromFilmSpace, in: film}\n"
            "  - {id: out, type: Write, in: back, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "already has a film.L channel"));
    EXPECT_TRUE(f.untouched());
}

// --- Odd paths ----------------------------------------------------------------------------

TEST(RobustPaths, OutputPathWithTrailingSlash) {
    for (const char* file : {"newdir/", "out.exr/", "sub/"}) {
        SCOPED_TRACE(file);
        RobustFolder f;
        f.scene(writeScene(file));
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "node 'out'"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustPaths, EmptyFileStrings) {
    for (const std::string& text : {writeScene("\"\""), sceneHeader() + "  - {id: plate, type: Read, file: \"\"}\n" +
                                                            "  - {id: out, type: Write, in: plate, file: out.exr}\n"}) {
        RobustFolder f;
        f.scene(text);
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "'file'"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustPaths, WriteIntoProc) {
    RobustFolder f;
    f.scene(writeScene("/proc/self/filmcomp-out.exr"));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "node 'out'"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustPaths, ReadFromProc) {
    for (const char* file : {"/proc/self/status", "/proc/self/mem", "/proc/self/fd/0"}) {
        SCOPED_TRACE(file);
        RobustFolder f;
        f.scene(sceneHeader() + "  - {id: plate, type: Read, file: " + file + "}\n" +
                "  - {id: out, type: Write, in: plate, file: out.exr}\n");
        const CliResult r = f.run("render scene.yaml", 20);
        EXPECT_TRUE(cleanFailure(r, "node 'plate'"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustPaths, DotDotIntoASiblingFolderIsAllowed) {
    // Leaving the scene folder is legitimate (a shot's renders beside its scenes): it writes
    // exactly where asked.
    RobustFolder f;
    f.scene(plateScene("../renders/out.exr"));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(readableImage(f.root() / "renders" / "out.exr", 16, 16));
    EXPECT_TRUE(f.untouched({"renders", "renders/out.exr"}));  // the old work/out.exr untouched
}

TEST(RobustPaths, OverlongFileNameToWrite) {
    RobustFolder f;
    f.scene(writeScene(std::string(300, 'a') + ".exr"));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "node 'out'"));
    EXPECT_TRUE(f.untouched());  // no temporary left behind
}

TEST(RobustPaths, OverlongFolderNameToWrite) {
    RobustFolder f;
    f.scene(writeScene("sub/" + std::string(256, 'd') + "/out.exr"));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "node 'out'"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustPaths, OverlongFileNameToRead) {
    RobustFolder f;
    f.scene(sceneHeader() + "  - {id: plate, type: Read, file: " + std::string(300, 'p') + ".exr}\n" +
            "  - {id: out, type: Write, in: plate, file: out.exr}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(cleanFailure(r, "node 'plate'"));
    EXPECT_TRUE(f.untouched());
}

TEST(RobustPaths, NonUtf8BytesInPaths) {
    // Linux file names are bytes: written where asked, or refused cleanly.
    RobustFolder f;
    f.scene(writeScene("\"sub/r\xE9sultat\xFF.exr\""));
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeededOrCleanFailure(r));
    if (r.status != 0) {
        EXPECT_TRUE(f.untouched());
    } else {
        for (const std::string& d : f.damage())
            EXPECT_EQ(d.rfind("work/sub/r", 0), 0u) << "written outside the folder asked for: " << d;
    }
}

TEST(RobustPaths, FileThatIsADirectory) {
    RobustFolder f;
    fs::create_directory(f.path("dir.exr"));
    f.write("dir.exr/inside.txt", "keep\n");
    for (const std::string& text : {writeScene("dir.exr"), sceneHeader() + "  - {id: plate, type: Read, file: sub/}\n" +
                                                               "  - {id: out, type: Write, in: plate, file: out.exr}\n"}) {
        f.scene(text);
        const CliResult r = f.run("render scene.yaml");
        EXPECT_TRUE(cleanFailure(r, "node '"));
        EXPECT_TRUE(f.untouched());
    }
}

TEST(RobustPaths, RelativePathsStartAtTheSceneFolder) {
    // The CLI runs in the folder above the scene, and in an unrelated one with an absolute path.
    RobustFolder f;
    f.scene(plateScene("result.exr"));
    fs::create_directory(f.root() / "elsewhere");
    CliResult r = f.run("render work/scene.yaml", 30, "", f.root());
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(readableImage(f.path("result.exr"), 16, 16));
    EXPECT_TRUE(f.untouched({"work/result.exr"}));
    fs::remove(f.path("result.exr"));
    r = f.run("render " + shellQuote(f.path("scene.yaml").string()), 30, "", f.root() / "elsewhere");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(readableImage(f.path("result.exr"), 16, 16));
    EXPECT_TRUE(f.untouched({"work/result.exr"}));
}

TEST(RobustPaths, SpacesAndUnicodeInPathsWork) {
    RobustFolder f;
    fs::copy_file(f.path("plate.exr"), f.path("my plate \xC3\xA9.exr"));
    f.scene(sceneHeader() +
            "  - {id: plate, type: Read, file: \"my plate \xC3\xA9.exr\"}\n"
            "  - {id: out, type: Write, in: plate, file: \"sortie \xE6\x97\xA5/r\xC3\xA9sultat final.exr\"}\n");
    const CliResult r = f.run("render scene.yaml");
    EXPECT_TRUE(succeeded(r));
    EXPECT_TRUE(readableImage(f.path("sortie \xE6\x97\xA5/r\xC3\xA9sultat final.exr"), 16, 16));
    EXPECT_TRUE(f.untouched({"work/sortie \xE6\x97\xA5"}));
}

TEST(RobustPaths, ScenePathWithTrailingSlash) {
    RobustFolder f;
    f.scene(plateScene());
    const CliResult r = f.run("render scene.yaml/");
    EXPECT_TRUE(cleanFailure(r, "scene.yaml"));
    EXPECT_TRUE(f.untouched());
}

}  // namespace
