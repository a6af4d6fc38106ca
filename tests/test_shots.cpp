// Shots through the library and the command line: graphs at frames, keyframed values, image
// sequences and missing frames, variables, resuming, and what a shot's render prints and writes.
#include "tests/cli_harness.h"
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <filmcomp/frames.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace filmcomp;
using filmcomp::testing::CliResult;
using filmcomp::testing::isolatedOptions;
using filmcomp::testing::loadError;
using filmcomp::testing::runCli;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;
using ::testing::HasSubstr;

namespace {

// A text file `name` in `dir`; its path.
std::string writeText(const TempDir& dir, const std::string& name, const std::string& text) {
    filmcomp::testing::writeBytes(dir.file(name), text);
    return dir.file(name);
}

// Frame `frame` of a small sequence: its pixels say which frame it is.
void writeFrame(const std::string& path, int frame) {
    writeExr(path, 40, 24, {"R", "G", "B"}, [&](int x, int y, int c) { return float(frame * 100 + x + y + c); });
}

float firstValue(const ImageBuffer& image) { return image.pixel(image.box().x0, image.box().y0)[0]; }

const Graph::Entry& entryOf(const Graph& g, const std::string& id) { return g.entry(size_t(g.find(id))); }

// A plate with one light at (2000, 30), all at depth 4 m, blurred through a 50 mm f/2 lens whose
// focus is pulled from 2 m at frame 1 to 3 m at frame 5.
const char* kFocusPull = R"(filmcomp: 1
settings: {frames: 1-7}
nodes:
  - {id: plate, type: Read, file: PLATE}
  - {id: film, type: ToFilmSpace, in: plate}
  - id: blur
    type: Defocus
    in: film
    aperture: {blades: 0}
    camera: {focal_length_mm: 50, fstop: 2, sensor_width_mm: 36, focus_distance: {keys: [[1, 2], [5, 3]]}}
  - {id: out, type: FromFilmSpace, in: blur}
)";

TEST(Shots, KeyframedFocusPullChangesTheBokehAsTheKeysSay) {
    TempDir dir;
    const std::string plate = dir.file("lens.exr");
    writeExr(plate, 4000, 61, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 4.f;
        return x == 2000 && y == 30 ? 1.f : 0.f;
    });
    std::string yaml = kFocusPull;
    yaml.replace(yaml.find("PLATE"), 5, plate);
    const Scene scene = sceneFromText(yaml);
    Engine engine(scene.graph, isolatedOptions());
    for (int frame = 1; frame <= 7; ++frame) {
        engine.setFrame(frame);
        const ImageBuffer out = engine.render("out", Box2i{1950, 0, 2050, 61});
        int width = 0;
        for (int x = 1950; x < 2050; ++x) width += out.pixel(x, 30)[0] > 0.5f;
        // Linear between the keys, the last key's value after it; the thin-lens diameter in px
        // of a pinhole plate (docs/camera.md).
        const double focus = 2 + 0.25 * (std::min(frame, 5) - 1), f = 0.05, z = 4;
        const double expected = f * f * std::fabs(z - focus) / (2 * z * focus) * 1000 / 36 * 4000;
        EXPECT_NEAR(width, expected, 1.0) << "frame " << frame;
    }
}

TEST(Shots, NodesThatDoNotDependOnTheFrameAreSharedAcrossFrames) {
    const Scene scene = sceneFromText(R"(filmcomp: 1
settings: {frames: 1-4}
nodes:
  - {id: plate, type: Checkerboard, size: [64, 32]}
  - {id: grade, type: Grade, in: plate, gain: {keys: [[1, 1], [3, 2]], interpolation: smooth}}
  - {id: fixed, type: Grade, in: plate, gain: 2}
)");
    const auto at1 = scene.graph, at2 = scene.graph->atFrame(2), at3 = scene.graph->atFrame(3),
               at4 = scene.graph->atFrame(4);
    EXPECT_EQ(at1->frame(), 1);
    EXPECT_EQ(at2->frame(), 2);
    EXPECT_EQ(entryOf(*at1, "plate").node, entryOf(*at2, "plate").node);
    EXPECT_EQ(entryOf(*at1, "fixed").node, entryOf(*at2, "fixed").node);
    EXPECT_EQ(entryOf(*at1, "fixed").hash, entryOf(*at2, "fixed").hash);
    EXPECT_NE(entryOf(*at1, "grade").node, entryOf(*at2, "grade").node);
    EXPECT_NE(entryOf(*at1, "grade").hash, entryOf(*at2, "grade").hash);
    // After the last key the value holds, and so does the cache identity.
    EXPECT_EQ(entryOf(*at3, "grade").hash, entryOf(*at4, "grade").hash);
    const Value* gain = NodeParams(entryOf(*at2, "grade").decl).find("gain");
    ASSERT_TRUE(gain && gain->isNumber());
    EXPECT_GT(gain->asNumber(), 1);
    EXPECT_LT(gain->asNumber(), 2);
    EXPECT_EQ(scene.graph->atFrame(1), scene.graph);
}

TEST(Shots, KeyedWholeNumbersTakeTheNearestWholeNumber) {
    const Scene scene = sceneFromText("filmcomp: 1\nsettings: {frames: 1-3}\nnodes:\n"
                                      "  - {id: c, type: Checkerboard, square: {keys: [[1, 2], [3, 3]]}}\n");
    const auto at2 = scene.graph->atFrame(2);
    const Value* square = NodeParams(entryOf(*at2, "c").decl).find("square");
    ASSERT_TRUE(square);
    EXPECT_EQ(square->asNumber(), 3) << "2.5 rounds away from zero";
}

TEST(Shots, AStillPlateIsDecodedOnceForTheWholeShot) {
    TempDir dir;
    writeFrame(dir.file("still.exr"), 0);
    const Scene scene = sceneFromText("filmcomp: 1\nsettings: {frames: 1-3}\nnodes:\n"
                                      "  - {id: plate, type: Read, file: " + dir.file("still.exr") + "}\n"
                                      "  - {id: grade, type: Grade, in: plate, gain: frame}\n");
    Engine engine(scene.graph, isolatedOptions());
    for (int frame = 1; frame <= 3; ++frame) {
        engine.setFrame(frame);
        const ImageBuffer out = engine.render("grade");
        EXPECT_FLOAT_EQ(out.pixel(3, 0)[0], 3.f * float(frame)) << "gain: frame";
        EXPECT_EQ(engine.stats().nodes.at("plate").tiles, frame == 1 ? 1 : 0) << "frame " << frame;
        EXPECT_EQ(engine.stats().nodes.at("grade").tiles, 1);
    }
}

TEST(Shots, DefocusKeepsItsStainsFromFrameToFrame) {
    TempDir dir;
    for (int frame = 1; frame <= 2; ++frame) writeFrame(dir.file("plate.000" + std::to_string(frame) + ".exr"), frame);
    const Scene scene = parseScene("filmcomp: 1\nsettings: {frames: 1-2}\nnodes:\n"
                                   "  - {id: plate, type: Read, file: plate.####.exr}\n"
                                   "  - {id: blur, type: Defocus, in: plate, size: 13.375}\n",
                                   "test.yaml", dir.path().string());
    Engine engine(scene.graph, isolatedOptions());
    const std::string kept = "stains kept from an earlier render";
    engine.render("blur");
    engine.setFrame(2);
    const ImageBuffer second = engine.render("blur");
    EXPECT_THAT(engine.stats().nodes.at("blur").notes, ::testing::Contains(kept));
    // That the kept stains are the stains a frame makes alone: ShotsCli.RendersEveryFrameAsASingleFrameRenderWould.
    EXPECT_EQ(second.box(), Box2i(0, 0, 40, 24));
}

// Chromatic aberration at multires asks for 9 stain sets (3 colours x 3 resolutions): all kept,
// or the second frame would rebuild every one (a cache of 8 misses each time, oldest first).
TEST(Shots, ChromaticMultiresDefocusKeepsAllItsStainSets) {
    TempDir dir;
    for (int frame = 1; frame <= 2; ++frame) writeFrame(dir.file("plate.000" + std::to_string(frame) + ".exr"), frame);
    const Scene scene = parseScene("filmcomp: 1\nsettings: {frames: 1-2}\nnodes:\n"
                                   "  - {id: plate, type: Read, file: plate.####.exr}\n"
                                   "  - {id: blur, type: Defocus, in: plate, size: 100.5, quality: multires,\n"
                                   "     aperture: {chromatic_aberration: 0.05}}\n",
                                   "test.yaml", dir.path().string());
    Engine engine(scene.graph, isolatedOptions());
    engine.render("blur");
    engine.setFrame(2);
    engine.render("blur");
    EXPECT_THAT(engine.stats().nodes.at("blur").notes, ::testing::Contains("stains kept from an earlier render"));
}

TEST(Shots, ApertureImagesMayBeASequenceToo) {
    TempDir dir;
    writeExr(dir.file("light.exr"), 33, 33, {"R", "G", "B"}, [](int x, int y, int) { return x == 16 && y == 16 ? 1.f : 0.f; });
    // Frame 1: the whole square; frame 2: its left half.
    for (int frame = 1; frame <= 2; ++frame)
        writeExr(dir.file("iris." + std::to_string(frame) + ".exr"), 16, 16, {"R"},
                 [&](int x, int, int) { return frame == 1 || x < 8 ? 1.f : 0.f; });
    auto scene = [&](const std::string& settings, const std::string& iris) {
        return parseScene("filmcomp: 1\n" + settings + "nodes:\n  - {id: plate, type: Read, file: light.exr}\n"
                          "  - {id: blur, type: Defocus, in: plate, size: 11, aperture: {image: " + iris + "}}\n",
                          "test.yaml", dir.path().string());
    };
    const Scene shot = scene("settings: {frames: 1-2}\n", "iris.@.exr");
    Engine engine(shot.graph, isolatedOptions());
    const ImageBuffer first = engine.render("blur");
    engine.setFrame(2);
    const ImageBuffer second = engine.render("blur");
    EXPECT_FALSE(sameBits(first, second));
    EXPECT_TRUE(sameBits(first, Engine(scene("", "iris.1.exr").graph, isolatedOptions()).render("blur")));
    EXPECT_TRUE(sameBits(second, Engine(scene("", "iris.2.exr").graph, isolatedOptions()).render("blur")));
}

TEST(Shots, SequencesAndKeysNeedAFrame) {
    EXPECT_THAT(loadError("filmcomp: 1\nnodes:\n  - {id: r, type: Read, file: plate.####.exr}\n"),
                HasSubstr("test.yaml:3:31: node 'r': 'file': 'plate.####.exr' names a frame sequence"));
    EXPECT_THAT(loadError("filmcomp: 1\nnodes:\n  - {id: c, type: Checkerboard, square: {keys: [[1, 2], [2, 4]]}}\n"),
                HasSubstr("'square' is keyframed"));
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {frames: 1-2}\nnodes:\n"
                            "  - {id: c, type: Grade, in: c, gain: {keys: [[2, 0], [1, 1]]}}\n"),
                HasSubstr("test.yaml:4:"));
    EXPECT_THAT(loadError("filmcomp: 1\nsettings: {frames: 10-1}\nnodes: []\n"), HasSubstr("test.yaml:2:20: 'frames': frame list '10-1'"));
}

TEST(Shots, ReadsTheFrameOfASequenceAndStandsInForMissingOnes) {
    TempDir dir;
    for (int frame : {1, 2, 4}) writeFrame(dir.file("plate." + std::string(frame < 10 ? "000" : "00") + std::to_string(frame) + ".exr"), frame);
    const std::string yaml = "filmcomp: 1\nsettings: {frames: 0-5}\nnodes:\n"
                             "  - {id: plate, type: Read, file: plate.####.exr}\n";
    auto at = [&](MissingFrames policy, int frame) {
        LoadOptions options;
        options.missingFrames = policy;
        options.frames = std::vector<int>{frame};
        const Scene scene = parseScene(yaml, "test.yaml", dir.path().string(), options);
        Engine engine(scene.graph, isolatedOptions());
        return engine.render("plate");
    };
    EXPECT_EQ(firstValue(at(MissingFrames::Error, 2)), 200.f);
    EXPECT_EQ(firstValue(at(MissingFrames::Error, 4)), 400.f);
    try {
        at(MissingFrames::Error, 3);
        ADD_FAILURE() << "a missing frame rendered";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("frame 3 of '" + dir.file("plate.####.exr") + "' is missing"));
        EXPECT_THAT(e.what(), HasSubstr(dir.file("plate.0003.exr")));
        EXPECT_THAT(e.what(), HasSubstr("test.yaml:4:"));
    }
    EXPECT_EQ(firstValue(at(MissingFrames::Hold, 3)), 200.f);
    EXPECT_EQ(firstValue(at(MissingFrames::Hold, 5)), 400.f);
    EXPECT_EQ(firstValue(at(MissingFrames::Hold, 0)), 100.f) << "before the first frame: the first";
    const ImageBuffer black = at(MissingFrames::Black, 3);
    EXPECT_EQ(black.box(), Box2i(0, 0, 40, 24));
    for (int64_t i = 0; i < black.box().area() * 3; ++i) ASSERT_EQ(black.data()[i], 0.f);
}

TEST(Shots, VariablesExpandFromTheCommandLineThenTheEnvironment) {
    ::setenv("FILMCOMP_TEST_SHOT", "env", 1);
    const std::string yaml = "filmcomp: 1\nnodes:\n"
                             "  - id: c\n    type: Checkerboard\n    size:\n      - ${FILMCOMP_TEST_SIZE}\n      - 8\n"
                             "  - {id: out, type: Write, in: c, file: \"${FILMCOMP_TEST_SHOT}/$${X}.exr\"}\n";
    LoadOptions options;
    options.variables = {{"FILMCOMP_TEST_SIZE", "16"}};
    const Scene scene = parseScene(yaml, "test.yaml", "/shots", options);
    EXPECT_EQ(entryOf(*scene.graph, "out").node->filesWritten(), std::vector<std::string>{"/shots/env/${X}.exr"});
    EXPECT_EQ(Engine(scene.graph, isolatedOptions()).info("c").dataWindow, Box2i(0, 0, 16, 8));
    options.variables["FILMCOMP_TEST_SHOT"] = "given";
    EXPECT_EQ(entryOf(*parseScene(yaml, "test.yaml", "/shots", options).graph, "out").node->filesWritten(),
              std::vector<std::string>{"/shots/given/${X}.exr"});
    ::unsetenv("FILMCOMP_TEST_SHOT");
    EXPECT_THAT(loadError(yaml, options), ::testing::IsEmpty());
    options.variables.erase("FILMCOMP_TEST_SHOT");
    EXPECT_THAT(loadError(yaml, options), HasSubstr("test.yaml:8:41: undefined variable ${FILMCOMP_TEST_SHOT}"));
}

TEST(Shots, SetPathsAreRelativeToTheCurrentFolder) {
    LoadOptions options;
    options.overrides = {parseOverride("out.file=here.exr")};
    const Scene scene = parseScene("filmcomp: 1\nnodes:\n  - {id: c, type: Checkerboard}\n"
                                   "  - {id: in, type: Read, file: plate.exr}\n"
                                   "  - {id: out, type: Write, in: c, file: there.exr}\n",
                                   "test.yaml", "/shots/a", options);
    EXPECT_EQ(entryOf(*scene.graph, "out").node->filesWritten(), std::vector<std::string>{"here.exr"});
    EXPECT_EQ(entryOf(*scene.graph, "in").node->filesRead(), std::vector<std::string>{"/shots/a/plate.exr"});
}

// ---- The command line ---------------------------------------------------------------------

const char* kShot = R"(filmcomp: 1
settings: {frames: 1-3}
nodes:
  - {id: plate, type: Read, file: in/plate.####.exr}
  - {id: grade, type: Grade, in: plate, gain: {keys: [[1, 1], [3, 0.5]]}}
  - {id: blur, type: Defocus, in: grade, size: 5}
  - {id: out, type: Write, in: blur, file: out/comp.%04d.exr}
)";

struct ShotDir {
    TempDir dir;
    std::string scene;
    ShotDir() {
        std::filesystem::create_directories(dir.file("in"));
        for (int frame = 1; frame <= 3; ++frame) writeFrame(dir.file("in/plate.000" + std::to_string(frame) + ".exr"), frame);
        scene = writeText(dir, "shot.yaml", kShot);
    }
    std::string out(int frame) const { return dir.file("out/comp.000" + std::to_string(frame) + ".exr"); }
    CliResult run(const std::string& args) const { return runCli(dir.path(), args); }
};

TEST(ShotsCli, RendersEveryFrameAsASingleFrameRenderWould) {
    ShotDir shot;
    const CliResult r = shot.run("render " + shot.scene + " --progress lines --stats stats.json");
    ASSERT_EQ(r.status, 0) << r.out;
    for (int frame = 1; frame <= 3; ++frame)
        EXPECT_THAT(r.out, HasSubstr("frame " + std::to_string(frame) + " done in ")) << r.out;
    EXPECT_THAT(r.out, HasSubstr("(3/3)"));
    EXPECT_THAT(r.out, HasSubstr("wrote " + shot.out(2)));
    const std::string stats = filmcomp::testing::readBytes(shot.dir.file("stats.json"));
    EXPECT_THAT(stats, HasSubstr("{\"frame\": 3, \"seconds\": "));
    const std::string shotFrame2 = filmcomp::testing::readBytes(shot.out(2));
    std::filesystem::remove_all(shot.dir.file("out"));
    ASSERT_EQ(shot.run("render " + shot.scene + " --frames 2 --quiet").status, 0);
    EXPECT_EQ(filmcomp::testing::readBytes(shot.out(2)), shotFrame2) << "a shot's frame is the frame alone";
    EXPECT_FALSE(std::filesystem::exists(shot.out(1)));
}

TEST(ShotsCli, SkipExistingRendersOnlyWhatIsMissing) {
    ShotDir shot;
    ASSERT_EQ(shot.run("render " + shot.scene + " --quiet").status, 0);
    std::filesystem::remove(shot.out(2));
    const auto before = std::filesystem::last_write_time(shot.out(1));
    const CliResult r = shot.run("render " + shot.scene + " --skip-existing --progress lines");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("frame 1 skipped"));
    EXPECT_THAT(r.out, HasSubstr("frame 2 done in"));
    EXPECT_THAT(r.out, HasSubstr("frame 3 skipped"));
    EXPECT_TRUE(std::filesystem::exists(shot.out(2)));
    EXPECT_EQ(std::filesystem::last_write_time(shot.out(1)), before);
}

TEST(ShotsCli, VariablesComeFromTheCommandLineBeforeTheEnvironment) {
    ShotDir shot;
    const std::string scene = writeText(shot.dir, "var.yaml",
                                        "filmcomp: 1\nnodes:\n  - {id: c, type: Checkerboard, size: [8, 8]}\n"
                                        "  - {id: out, type: Write, in: c, file: \"${SHOT}_${TAKE}.exr\"}\n");
    const CliResult r = runCli(shot.dir.path(), "render " + scene + " --var SHOT=sh010 --var TAKE=t1 --var TAKE=t2 --quiet",
                               120, "SHOT=fromenv");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(std::filesystem::exists(shot.dir.file("sh010_t2.exr")));
    const CliResult fromEnvironment = runCli(shot.dir.path(), "render " + scene + " --var TAKE=t3 --quiet", 120,
                                             "SHOT=fromenv");
    ASSERT_EQ(fromEnvironment.status, 0) << fromEnvironment.out;
    EXPECT_TRUE(std::filesystem::exists(shot.dir.file("fromenv_t3.exr")));
    const CliResult undefined = shot.run("render " + scene + " --quiet");
    EXPECT_EQ(undefined.status, 1);
    EXPECT_THAT(undefined.out, HasSubstr("var.yaml:4:41: undefined variable ${SHOT}"));
}

TEST(ShotsCli, BadShotsFailBeforeWritingAnything) {
    ShotDir shot;
    struct Case {
        std::string args, message;
    };
    const std::vector<Case> cases = {
        {"--frames 10-1", "--frames 10-1: "},
        {"--frames 1-x", "--frames 1-x: "},
        {"--frames ''", "--frames : "},
        {"--frames 1-4", "frame 4 of '"},
        {"--missing-frames sometimes", "--missing-frames sometimes: "},
        {"--set out.file=same.exr", "frames 1 and 2 both write '"},
        {"--frames 1,1", "--frames 1,1: "},
        {"--var =x", "--var expects NAME=VALUE"},
    };
    for (const Case& c : cases) {
        const CliResult r = shot.run("render " + shot.scene + " " + c.args);
        EXPECT_NE(r.status, 0) << c.args;
        EXPECT_THAT(r.out, HasSubstr(c.message)) << c.args;
        EXPECT_FALSE(std::filesystem::exists(shot.dir.file("out"))) << c.args;
        EXPECT_FALSE(std::filesystem::exists(shot.dir.file("same.exr"))) << c.args;
    }
    const std::string still = writeText(shot.dir, "still.yaml",
                                        "filmcomp: 1\nnodes:\n  - {id: c, type: Checkerboard}\n"
                                        "  - {id: out, type: Write, in: c, file: out/c.####.exr}\n");
    const CliResult r = shot.run("render " + still);
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.out, HasSubstr("still.yaml:4:41: node 'out': 'file': "));
    EXPECT_THAT(r.out, HasSubstr("give --frames or settings.frames"));
    EXPECT_FALSE(std::filesystem::exists(shot.dir.file("out")));
}

TEST(ShotsCli, ValidateChecksEveryFrame) {
    ShotDir shot;
    EXPECT_EQ(shot.run("validate " + shot.scene).status, 0);
    const CliResult r = shot.run("validate " + shot.scene + " --frames 2-5");
    EXPECT_EQ(r.status, 1);
    EXPECT_THAT(r.out, HasSubstr("frame 4 of '"));
    // Every node builds at frame 2, but there the depth no longer covers the image.
    const std::string shrinking = writeText(shot.dir, "shrinking.yaml",
                                            "filmcomp: 1\nsettings: {frames: 1-2}\nnodes:\n"
                                            "  - {id: plate, type: Checkerboard, size: [16, 16]}\n"
                                            "  - {id: z, type: Checkerboard, size: [{keys: [[1, 16], [2, 8]]}, 16]}\n"
                                            "  - {id: blur, type: Defocus, in: plate, depth: z, depth_channel: R,\n"
                                            "     curve: {points: [[0, 1], [1, 3]]}}\n");
    const CliResult later = shot.run("validate " + shrinking);
    EXPECT_EQ(later.status, 1) << later.out;
    EXPECT_THAT(later.out, HasSubstr("does not cover"));
}

}  // namespace
