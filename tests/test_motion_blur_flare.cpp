// MotionBlur and Flare on the shared scatter core, and chains of exposure-space ops.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <cmath>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

std::string dotPlate(const TempDir& dir, int w = 121, int h = 121) {
    const std::string plate = dir.file("dot.exr");
    writeExr(plate, w, h, {"R", "G", "B"}, [&](int x, int y, int c) { return x == w / 2 && y == h / 2 ? 2.f + float(c) : 0.f; });
    return plate;
}

Scene filmScene(const std::string& plate, const std::string& op) {
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                         "  - {id: film, type: ToFilmSpace, in: plate}\n"
                         "  - {id: op, " + op + ", in: film}\n"
                         "  - {id: out, type: FromFilmSpace, in: op}\n");
}

// Offsets (relative to the centre) of the lit pixels.
std::vector<std::pair<int, int>> litOffsets(const ImageBuffer& img, int cx, int cy) {
    std::vector<std::pair<int, int>> out;
    for (int y = img.box().y0; y < img.box().y1; ++y)
        for (int x = img.box().x0; x < img.box().x1; ++x)
            if (img.pixel(x, y)[0] != 0.f) out.emplace_back(x - cx, y - cy);
    return out;
}

TEST(MotionBlur, ConstantHorizontalStreakIsFortyPixels) {
    TempDir dir;
    const ImageBuffer out = renderNode(filmScene(dotPlate(dir), "type: MotionBlur, length: 40, angle: 0"), "out");
    const auto lit = litOffsets(out, 60, 60);
    // Centred shutter: offsets -20 ... 19 (half-open along the motion), 40 pixels, one row.
    ASSERT_EQ(lit.size(), 40u);
    for (size_t i = 0; i < lit.size(); ++i) {
        EXPECT_EQ(lit[i].second, 0);
        EXPECT_EQ(lit[i].first, -20 + int(i));
        EXPECT_NEAR(out.pixel(60 + lit[i].first, 60)[0], 2.f, 2e-5f);  // only the dot arrives: its colour
    }
}

TEST(MotionBlur, AngleNinetyGoesUpOnScreen) {
    TempDir dir;
    const ImageBuffer out =
        renderNode(filmScene(dotPlate(dir), "type: MotionBlur, length: 30, angle: 90, shutter: [0, 0.5]"), "out");
    const auto lit = litOffsets(out, 60, 60);
    ASSERT_EQ(lit.size(), 30u);
    for (const auto& [dx, dy] : lit) {
        EXPECT_EQ(dx, 0);
        EXPECT_LE(dy, 0);  // y down in pixels: up on screen is negative dy
        EXPECT_GT(dy, -30);
    }
}

TEST(MotionBlur, VectorFieldEqualsConstantMotion) {
    TempDir dir;
    const std::string plate = dir.file("tex.exr"), vectors = dir.file("vec.exr");
    writeExr(plate, 96, 80, {"R", "G", "B"}, [](int x, int y, int c) { return (x * 3 + y * 5 + c) % 17 == 0 ? 6.f : 0.1f; });
    // 24 px over a 0.5-frame shutter at 30 degrees: (u, v) = 48 px/frame * (cos 30, sin 30).
    const float u = float(48 * std::cos(30 * M_PI / 180)), v = float(48 * std::sin(30 * M_PI / 180));
    writeExr(vectors, 96, 80, {"u", "v"}, [&](int, int, int c) { return c == 0 ? u : v; });
    const std::string head = "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                             "  - {id: vec, type: Read, file: " + vectors + "}\n  - {id: film, type: ToFilmSpace, in: plate}\n";
    const ImageBuffer constant = renderNode(sceneFromText(head + "  - {id: op, type: MotionBlur, in: film, length: 24, angle: 30}\n"), "op");
    const ImageBuffer field = renderNode(sceneFromText(head + "  - {id: op, type: MotionBlur, in: film, vectors: vec}\n"), "op");
    EXPECT_TRUE(sameBits(constant, field));
}

TEST(MotionBlur, ShortPathsLeaveThePixelUntouched) {
    TempDir dir;
    Scene s = filmScene(dotPlate(dir), "type: MotionBlur, length: 0.8, angle: 10");
    Engine engine(s.graph);
    EXPECT_TRUE(sameBits(engine.render("op"), renderNode(s, "film")));
    EXPECT_EQ(engine.stats().nodes.at("op").skippedTiles, engine.stats().nodes.at("op").tiles);
}

TEST(MotionBlur, ClosedSceneShutterSkipsAndSaysSo) {
    TempDir dir;
    Scene s = sceneFromText("filmcomp: 1\nsettings: {camera: {shutter: [0, 0]}}\nnodes:\n"
                            "  - {id: plate, type: Read, file: " + dotPlate(dir) + "}\n"
                            "  - {id: op, type: MotionBlur, in: plate, length: 30, camera: scene}\n");
    RenderOptions o;
    o.settings.camera = s.settings.camera;
    Engine engine(s.graph, o);
    engine.render("op");
    const NodeStats& st = engine.stats().nodes.at("op");
    EXPECT_EQ(st.skippedTiles, st.tiles);
    ASSERT_EQ(st.notes.size(), 1u);
    EXPECT_THAT(st.notes[0], ::testing::HasSubstr("shutter closed"));
}

// Angles of the rays a single emitter produces, from the lit pixels at distance ~20.
std::vector<double> rayAngles(const ImageBuffer& img, int cx, int cy) {
    std::vector<double> angles;
    for (const auto& [dx, dy] : litOffsets(img, cx, cy)) {
        const double r = std::hypot(dx, dy);
        if (r > 19.5 && r < 20.6) angles.push_back(std::atan2(-dy, dx) * 180 / M_PI);  // screen angle, y up
    }
    return angles;
}

bool near(double a, double b) { return std::fabs(std::remainder(a - b, 360.0)) < 3.0; }

TEST(Flare, SixStreaksSixtyDegreesApart) {
    TempDir dir;
    const ImageBuffer out =
        renderNode(filmScene(dotPlate(dir), "type: Flare, threshold: 1, streaks: 6, length: 40, angle: 15"), "out");
    const std::vector<double> angles = rayAngles(out, 60, 60);
    ASSERT_FALSE(angles.empty());
    for (double a : angles) {
        bool onRay = false;
        for (int k = 0; k < 6; ++k) onRay |= near(a, 15 + 60 * k);
        EXPECT_TRUE(onRay) << a;
    }
    for (int k = 0; k < 6; ++k) {
        bool found = false;
        for (double a : angles) found |= near(a, 15 + 60 * k);
        EXPECT_TRUE(found) << "ray " << k;
    }
    // On black a ray shows the emitter's colour (film.L is scattered with it).
    const float* p = out.pixel(60 + 10, 60 - 3);  // on the 15-degree ray, 10 px out
    ASSERT_GT(p[0], 0.f);
    EXPECT_NEAR(p[1] / p[0], 3.f / 2.f, 1e-4f);
}

TEST(Flare, ThreeStreaksAtNinetyStartUp) {
    TempDir dir;
    const ImageBuffer out = renderNode(filmScene(dotPlate(dir), "type: Flare, streaks: 3, angle: 90, length: 30"), "out");
    EXPECT_GT(out.pixel(60, 60 - 15)[0], 0.f);   // up on screen
    EXPECT_EQ(out.pixel(60, 60 + 15)[0], 0.f);   // not down
    EXPECT_GT(out.pixel(60 + 13, 60 + 7)[0] + out.pixel(60 + 13, 60 + 8)[0], 0.f);  // 330 degrees
}

TEST(Flare, NothingAboveThresholdIsBitIdenticalAndSkipped) {
    TempDir dir;
    Scene s = filmScene(dotPlate(dir), "type: Flare, threshold: 1000");
    Engine engine(s.graph);
    EXPECT_TRUE(sameBits(engine.render("op"), renderNode(s, "film")));
    const NodeStats& st = engine.stats().nodes.at("op");
    EXPECT_EQ(st.skippedTiles, st.tiles);
    ASSERT_EQ(st.notes.size(), 1u);
    EXPECT_EQ(st.notes[0], "nothing above threshold 1000, skipped");
}

TEST(Flare, OrdinaryImagesGetLightAdded) {
    TempDir dir;
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + dotPlate(dir) + "}\n"
                            "  - {id: op, type: Flare, in: plate, streaks: 4, length: 20, gain: 0.5, falloff: 1}\n");
    const ImageBuffer out = renderNode(s, "op");
    EXPECT_FLOAT_EQ(out.pixel(60, 60)[0], 2.f);  // the emitter itself is unchanged
    // 10 px out along +x: gain * (1 - 10/20)^1 of the emitter = 0.25 * 2.
    EXPECT_NEAR(out.pixel(70, 60)[0], 0.5f, 1e-6f);
}

const char* kChain = R"(  - {id: film, type: ToFilmSpace, in: plate}
  - {id: dof, type: Defocus, in: film, curve: {points: [[1, 0], [8, 21]]}}
  - {id: mb, type: MotionBlur, in: dof, length: 17, angle: 20}
  - {id: fl, type: Flare, in: mb, threshold: 50, streaks: 4, length: 25, glow: {size: 9, gain: 0.2}}
  - {id: out, type: FromFilmSpace, in: fl}
)";

TEST(ExposureChain, HdrInputStaysFiniteAndInvariant) {
    TempDir dir;
    const std::string plate = dir.file("hdr.exr");
    writeExr(plate, 160, 100, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 1.f + float(x) / 20.f;
        if (x == 40 && y == 50) return 65504.f;
        if (x == 120 && y == 30) return 1e30f;
        return (x * 7 + y * 11) % 23 == 0 ? 30.f : 0.02f * float(1 + (x + c) % 4);
    });
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n" + kChain);
    const ImageBuffer reference = renderNode(s, "out", 1, 128);
    for (size_t i = 0; i < reference.pixelCount() * 4; ++i) ASSERT_TRUE(std::isfinite(reference.data()[i])) << i;
    for (int threads : {2, 8})
        for (int tile : {16, 64}) EXPECT_TRUE(sameBits(reference, renderNode(s, "out", threads, tile))) << threads << "/" << tile;
}

TEST(ExposureChain, OpsComputeOnlyTheTilesTheirConsumersNeed) {
    TempDir dir;
    const std::string plate = dir.file("big.exr");
    writeExr(plate, 512, 256, {"R", "G", "B", "Z"}, [](int x, int, int c) { return c == 3 ? 3.f : float(x % 5) * 0.1f; });
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                            "  - {id: film, type: ToFilmSpace, in: plate}\n"
                            "  - {id: mb, type: MotionBlur, in: film, length: 10, angle: 0}\n"
                            "  - {id: out, type: FromFilmSpace, in: mb}\n");
    RenderOptions o;
    o.tileSize = 64;
    Engine engine(s.graph, o);
    engine.render("out", Box2i{130, 70, 180, 120});  // inside tile (2, 1)
    EXPECT_EQ(engine.stats().nodes.at("out").tiles, 1);
    EXPECT_EQ(engine.stats().nodes.at("mb").tiles, 1);
    // The streak reaches 5 px: the motion blur tile needs its row neighbours only.
    EXPECT_EQ(engine.stats().nodes.at("film").tiles, 3 * 3);
}

}  // namespace
