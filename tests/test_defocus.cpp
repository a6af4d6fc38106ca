// Defocus through the engine: the paper's pipeline ToFilmSpace -> Defocus -> FromFilmSpace, and
// Defocus on ordinary images. Pixel-exact checks where the method allows them.
#include "tests/hard_cases/hard_case_util.h"
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/kernels/stain.h"

#include <cmath>
#include <random>
#include <sstream>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

// A scene reading `plate` and running `chain` (YAML node lines, the first reading id "plate").
Scene chainScene(const std::string& plate, const std::string& chain) {
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n" + chain);
}

const char* kFilmChain = R"(  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, SIZE}
  - {id: out, type: FromFilmSpace, in: blur}
)";

std::string filmChain(const std::string& defocusParams) {
    std::string s = kFilmChain;
    s.replace(s.find("SIZE"), 4, defocusParams);
    return s;
}

TEST(Defocus, SingleLightGivesExactlyTheApertureShape) {
    TempDir dir;
    const std::string plate = dir.file("dot.exr");
    writeExr(plate, 81, 81, {"R", "G", "B"}, [](int x, int y, int c) { return x == 40 && y == 40 ? (c == 0 ? 8.f : 4.f) : 0.f; });
    for (const char* aperture : {"{blades: 6, rotation: 0}", "{blades: 6, rotation: 30}", "{blades: 5, rotation: 90, roundness: 0.5}"}) {
        Scene s = chainScene(plate, filmChain(std::string("antialias: false, size: 41, aperture: ") + aperture));
        const ImageBuffer out = renderNode(s, "out");
        int lit = 0;
        for (int y = 0; y < 81; ++y)
            for (int x = 0; x < 81; ++x) {
                const float* p = out.pixel(x, y);
                if (p[0] != 0.f) {
                    // Only the light arrives here, so film space gives back its colour exactly (to rounding).
                    EXPECT_NEAR(p[0], 8.f, 8e-5f) << aperture << " at " << x << "," << y;
                    EXPECT_NEAR(p[1], 4.f, 4e-5f);
                    ++lit;
                } else {
                    EXPECT_EQ(p[1], 0.f);
                }
            }
        // The hexagon (circumradius 20.5) has area 3*sqrt(3)/2 r^2 = 1092 px.
        if (std::string(aperture).find("blades: 6") != std::string::npos) {
            EXPECT_NEAR(lit, 1092, 40) << aperture;
        }
    }
}

// Optical vignetting: off the centre the stain is cut by a circle moved towards the centre, so a
// light near the top-left corner loses the top-left of its disc (nearer the corner) and keeps the
// bottom-right; at the centre nothing is cut.
TEST(Defocus, CatsEyeCutsTheSideAwayFromTheCentre) {
    TempDir dir;
    const std::string plate = dir.file("dots.exr");
    writeExr(plate, 201, 201, {"R", "G", "B"}, [](int x, int y, int) {
        return (x == 30 && y == 30) || (x == 100 && y == 100) ? 1.f : 0.f;
    });
    auto render = [&](const std::string& aperture) {
        return renderNode(chainScene(plate, filmChain("size: 41, aperture: " + aperture)), "out");
    };
    const ImageBuffer cut = render("{blades: 0, cats_eye: 1}"), whole = render("{blades: 0}");
    auto lit = [](const ImageBuffer& b, int x, int y) { return b.pixel(x, y)[0] > 0.5f; };
    // The light at (30, 30) is 0.70 of the half diagonal from the frame's centre (100.5, 100.5),
    // so the cut circle's centre is 0.70 x 20.5 = 14 px towards the bottom right.
    EXPECT_TRUE(lit(whole, 30 - 14, 30 - 14));
    EXPECT_FALSE(lit(cut, 30 - 14, 30 - 14));
    EXPECT_TRUE(lit(cut, 30 + 14, 30 + 14));
    EXPECT_TRUE(lit(cut, 30 + 2, 30 + 2));
    // Across the radial direction the cut lens keeps its length: it is a cat's eye, not a shrink.
    EXPECT_TRUE(lit(cut, 30 + 3 + 10, 30 + 3 - 10));
    // The light at the centre: the same disc but for its rim (its zone's centre is 1 px off).
    int changed = 0, disc = 0;
    for (int y = 75; y < 126; ++y)
        for (int x = 75; x < 126; ++x) changed += lit(cut, x, y) != lit(whole, x, y), disc += lit(whole, x, y);
    EXPECT_LT(changed, disc / 50);
}

TEST(Defocus, ApertureOrientationOnScreen) {
    TempDir dir;
    const std::string plate = dir.file("dot.exr");
    writeExr(plate, 81, 81, {"R", "G", "B"}, [](int x, int y, int) { return x == 40 && y == 40 ? 1.f : 0.f; });
    auto lit = [&](const std::string& aperture, int x, int y) {
        Scene s = chainScene(plate, filmChain("size: 41, aperture: " + aperture));
        return renderNode(s, "out").pixel(x, y)[0] > 0.5f;
    };
    // Rotation 0: a corner on +x (screen right); top edge flat, so straight up at radius 20 is out.
    EXPECT_TRUE(lit("{blades: 6, rotation: 0}", 40 + 20, 40));
    EXPECT_FALSE(lit("{blades: 6, rotation: 0}", 40, 40 - 20));
    // Rotation 30 (counter-clockwise on screen): a corner points up (y down in pixels).
    EXPECT_TRUE(lit("{blades: 6, rotation: 30}", 40, 40 - 20));
    EXPECT_FALSE(lit("{blades: 6, rotation: 30}", 40 + 20, 40));
    // Five blades rotated 90: corner up, flat bottom.
    EXPECT_TRUE(lit("{blades: 5, rotation: 90}", 40, 40 - 20));
    EXPECT_FALSE(lit("{blades: 5, rotation: 90}", 40, 40 + 20));
}

TEST(Defocus, UniformImageStaysUniformEverywhere) {
    TempDir dir;
    const std::string plate = dir.file("flat.exr");
    writeExr(plate, 150, 90, {"R", "G", "B", "A"}, [](int, int, int c) { return c == 3 ? 1.f : 0.3f + 0.2f * c; });
    for (const char* stain : {"binary", "energy"}) {
        for (bool film : {true, false}) {
            const std::string params = std::string("size: 33, stain: ") + stain;
            Scene s = film ? chainScene(plate, filmChain(params))
                           : chainScene(plate, "  - {id: out, type: Defocus, in: plate, " + params + "}\n");
            const ImageBuffer out = renderNode(s, "out", 0, 32);
            for (int y = 0; y < 90; ++y)
                for (int x = 0; x < 150; ++x)
                    for (int c = 0; c < 4; ++c) {
                        const float expected = c == 3 ? 1.f : 0.3f + 0.2f * c;
                        ASSERT_NEAR(out.pixel(x, y)[c], expected, 1e-6f * expected)
                            << stain << (film ? " film" : " plain") << " at " << x << "," << y << " c" << c;
                    }
        }
    }
}

TEST(Defocus, BlackStaysBlackWithoutNaN) {
    TempDir dir;
    const std::string plate = dir.file("black.exr");
    writeExr(plate, 64, 64, {"R", "G", "B"}, [](int, int, int) { return 0.f; });
    Scene s = chainScene(plate, filmChain("size: 21"));
    const ImageBuffer out = renderNode(s, "out");
    for (size_t i = 0; i < out.pixelCount() * 3; ++i) ASSERT_EQ(out.data()[i], 0.f);
}

TEST(Defocus, EnergyModeConservesTheSum) {
    TempDir dir;
    const std::string plate = dir.file("lights.exr");
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 5.f);
    // Lights only away from the border, so no stain (diameter 15) is clipped.
    writeExr(plate, 96, 96, {"R", "G", "B"}, [&](int x, int y, int) {
        return x >= 10 && x < 86 && y >= 10 && y < 86 && (x * 7 + y * 3) % 11 == 0 ? u(rng) : 0.f;
    });
    Scene s = chainScene(plate, filmChain("size: 15, stain: energy"));
    const ImageBuffer before = renderNode(s, "film");
    const ImageBuffer after = renderNode(s, "blur");
    for (int c = 0; c < 4; ++c) {
        double a = 0, b = 0;
        for (size_t i = 0; i < before.pixelCount(); ++i) {
            a += before.data()[i * 4 + size_t(c)];
            b += after.data()[i * 4 + size_t(c)];
        }
        EXPECT_NEAR(b, a, 1e-5 * a) << "channel " << c;
    }
}

// A plate with lights, texture and a Z ramp, for invariance tests.
std::string texturedPlateWithDepth(const TempDir& dir, int w = 200, int h = 130) {
    const std::string plate = dir.file("textured.exr");
    writeExr(plate, w, h, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 1.0f + 9.0f * float(x) / 200.f + float(y % 7) * 0.3f;
        const bool light = (x * 13 + y * 7) % 97 == 0;
        return light ? 20.f + float(c) : 0.05f + 0.02f * float((x / 9 + y / 5 + c) % 5);
    });
    return plate;
}

const char* kDepthChain = R"(  - {id: film, type: ToFilmSpace, in: plate}
  - {id: blur, type: Defocus, in: film, curve: {points: [[1, 0], [4, 3], [7, 19], [10, 27]]}, aperture: {blades: 7, rotation: 11, roundness: 0.3}}
  - {id: out, type: FromFilmSpace, in: blur}
)";

TEST(Defocus, TileSizeAndThreadCountChangeNoBit) {
    TempDir dir;
    Scene s = chainScene(texturedPlateWithDepth(dir), kDepthChain);
    const ImageBuffer reference = renderNode(s, "out", 1, 128);
    for (int threads : {1, 2, 8})
        for (int tile : {16, 64, 256}) EXPECT_TRUE(sameBits(reference, renderNode(s, "out", threads, tile))) << threads << "/" << tile;
}

TEST(Defocus, TranslationInvariance) {
    TempDir dir;
    const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
    auto content = [](int x, int y, int c) {
        if (c == 3) return 2.f + float(x % 17) * 0.5f;
        return (x * 5 + y * 3) % 41 == 0 ? 9.f : 0.1f * float((x + y + c) % 3);
    };
    // b is a shifted by (37, 21) inside a larger frame, with a black margin around both.
    writeExr(a, 160, 120, {"R", "G", "B", "Z"}, [&](int x, int y, int c) {
        return x >= 30 && x < 110 && y >= 30 && y < 90 ? content(x - 30, y - 30, c) : (c == 3 ? 2.f : 0.f);
    });
    writeExr(b, 200, 160, {"R", "G", "B", "Z"}, [&](int x, int y, int c) {
        return x >= 67 && x < 147 && y >= 51 && y < 111 ? content(x - 67, y - 51, c) : (c == 3 ? 2.f : 0.f);
    });
    const std::string chain =
        "  - {id: film, type: ToFilmSpace, in: plate}\n"
        "  - {id: out, type: Defocus, in: film, curve: {points: [[2, 3], [10, 17]]}, max_size: 17}\n";
    const ImageBuffer outA = renderNode(chainScene(a, chain), "out", 0, 32);
    const ImageBuffer outB = renderNode(chainScene(b, chain), "out", 0, 48);
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x)
            for (int c = 0; c < 5; ++c) ASSERT_EQ(outA.pixel(x, y)[c], outB.pixel(x + 37, y + 21)[c]) << x << "," << y;
}

TEST(Defocus, SpanScatterEqualsBruteForceSplat) {
    TempDir dir;
    const std::string plate = texturedPlateWithDepth(dir, 120, 90);
    for (const char* aperture : {"{blades: 6}", "{blades: 0}", "{bezier: [[1, 0], [0.3, 0.3], [0.3, 0.3], [0, 1], [-0.3, 0.3], [-0.3, 0.3], [-1, 0], [-0.3, -0.3], [-0.3, -0.3], [0, -1], [0.3, -0.3], [0.3, -0.3]]}"}) {
        const std::string curve = std::string("curve: {points: [[1, 0], [10, 45]]}, aperture: ") + aperture;
        Scene s = chainScene(plate, "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                    "  - {id: exact, type: Defocus, in: film, " + curve + "}\n"
                                    "  - {id: reference, type: Defocus, in: film, quality: reference, " + curve + "}\n");
        const ImageBuffer exact = renderNode(s, "exact", 0, 64);
        const ImageBuffer reference = renderNode(s, "reference", 0, 64);
        for (size_t i = 0; i < exact.pixelCount() * 5; ++i)
            ASSERT_NEAR(exact.data()[i], reference.data()[i], 1e-6f * std::fabs(reference.data()[i]) + 1e-30f) << aperture << " " << i;
    }
}

TEST(Defocus, ThinLensDiameterMatchesHandComputation) {
    // f = 50 mm, N = 2, focus 2 m, depth 4 m, sensor 36 mm, 4000 px wide, a pinhole plate (the
    // default projection, docs/camera.md): 0.05^2 * 2 / (2 * 4 * 2) m = 0.3125 mm = 34.72 px.
    TempDir dir;
    const std::string plate = dir.file("lens.exr");
    writeExr(plate, 4000, 61, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 4.f;
        return x == 2000 && y == 30 ? 1.f : 0.f;
    });
    Scene s = chainScene(plate, "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                "  - {id: blur, type: Defocus, in: film, antialias: false, aperture: {blades: 0}, camera: {focal_length_mm: 50, fstop: 2, focus_distance: 2, sensor_width_mm: 36}}\n"
                                "  - {id: out, type: FromFilmSpace, in: blur}\n");
    const ImageBuffer out = renderNode(s, "out", 0, 128, Box2i{1950, 0, 2050, 61});
    int width = 0, height = 0;
    for (int x = 1950; x < 2050; ++x) width += out.pixel(x, 30)[0] > 0.5f;
    for (int y = 0; y < 61; ++y) height += out.pixel(2000, y)[0] > 0.5f;
    const double expected = 0.05 * 0.05 * 2 / (2 * 4 * 2) * 1000 / 36 * 4000;
    EXPECT_NEAR(width, expected, 1.0);
    EXPECT_NEAR(height, expected, 1.0);
}

TEST(Defocus, FocalLengthBeyondFocusIsAnError) {
    EXPECT_THAT(filmcomp::testing::loadError(
                    "filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n"
                    "  - {id: d, type: Defocus, in: c, camera: {focal_length_mm: 3000, fstop: 2, focus_distance: 2, sensor_width_mm: 36}}\n"),
                ::testing::HasSubstr("must be shorter than the focus distance"));
}

TEST(Defocus, SizeWithDepthIsAnError) {
    EXPECT_THAT(filmcomp::testing::loadError("filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n"
                                             "  - {id: d, type: Defocus, in: c, size: 4, curve: {points: [[0, 1]]}}\n"),
                ::testing::HasSubstr("test.yaml:4:41: node 'd': 'size'"));
}

TEST(Defocus, SizeZeroIsAnIdentityThatComputesNothing) {
    TempDir dir;
    Scene s = chainScene(texturedPlateWithDepth(dir), "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                                      "  - {id: blur, type: Defocus, in: film, size: 0}\n");
    RenderOptions o;
    o.tileSize = 64;
    Engine engine(s.graph, o);
    const ImageBuffer out = engine.render("blur");
    EXPECT_EQ(engine.stats().nodes.at("blur").tiles, 4 * 3);
    EXPECT_EQ(engine.stats().nodes.at("blur").skippedTiles, 4 * 3);
    EXPECT_TRUE(sameBits(out, renderNode(s, "film")));
}

TEST(Defocus, TilesReachedOnlyByOnePixelStainsArePassedThrough) {
    TempDir dir;
    const std::string plate = dir.file("half.exr");
    // Left half in focus (depth 1 -> diameter 0), right half far (diameter 9).
    writeExr(plate, 256, 64, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return x < 128 ? 1.f : 10.f;
        return float((x + y) % 3) * 0.2f;
    });
    Scene s = chainScene(plate, "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                "  - {id: blur, type: Defocus, in: film, curve: {points: [[1, 0], [10, 9]]}}\n");
    RenderOptions o;
    o.tileSize = 32;
    Engine engine(s.graph, o);
    const ImageBuffer out = engine.render("blur");
    // Tiles x in [0, 96) see only in-focus sources (reach 4 px): 3 columns x 2 rows skipped.
    EXPECT_EQ(engine.stats().nodes.at("blur").skippedTiles, 6);
    EXPECT_EQ(engine.stats().nodes.at("blur").tiles, 16);
    const ImageBuffer film = renderNode(s, "film");
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x)
            for (int c = 0; c < 5; ++c) ASSERT_EQ(out.pixel(x, y)[c], film.pixel(x, y)[c]);
}

// Stains up to 40 px ask for tiles of at least 80 px (Node::tileSize): 128 here, whatever the
// render's; the node after Defocus takes them too, the node before keeps the render's. The
// in-focus tile is passed through from an input cut on the other grid, and the pixels are
// those of any other tiling.
TEST(Defocus, BigStainsTakeBigTilesAndGiveTheSameBits) {
    TempDir dir;
    const std::string plate = dir.file("wide.exr");
    // Left half in focus (depth 1 -> diameter 0), right half far (diameter 40, reach 20).
    writeExr(plate, 512, 64, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return x < 256 ? 1.f : 10.f;
        return float((x + 2 * y) % 5) * 0.2f;
    });
    Scene s = chainScene(plate, "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                "  - {id: blur, type: Defocus, in: film, curve: {points: [[1, 0], [10, 40]]}}\n"
                                "  - {id: graded, type: Grade, in: blur, gain: 2}\n");
    RenderOptions o;
    o.tileSize = 32;
    Engine engine(s.graph, o);
    const ImageBuffer out = engine.render("graded");
    const RenderStats& st = engine.stats();
    EXPECT_EQ(st.nodes.at("film").tiles, 16 * 2);
    EXPECT_EQ(st.nodes.at("blur").tiles, 4);
    EXPECT_EQ(st.nodes.at("graded").tiles, 4);
    // Only [0, 128) is out of the far sources' reach (from x = 236 on).
    EXPECT_EQ(st.nodes.at("blur").skippedTiles, 1);
    const ImageBuffer film = renderNode(s, "film");
    const ImageBuffer blurred = engine.render("blur");
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 128; ++x)
            for (int c = 0; c < 5; ++c) ASSERT_EQ(blurred.pixel(x, y)[c], film.pixel(x, y)[c]) << x << " " << y;
    for (int tile : {16, 256})
        for (int threads : {1, 2}) EXPECT_TRUE(sameBits(out, renderNode(s, "graded", threads, tile))) << tile << " " << threads;
}

TEST(Defocus, DepthComesFromASeparateNode) {
    TempDir dir;
    const std::string plate = dir.file("rgb.exr"), depth = dir.file("depth.exr");
    writeExr(plate, 64, 64, {"R", "G", "B"}, [](int x, int y, int) { return x == 32 && y == 32 ? 1.f : 0.f; });
    writeExr(depth, 64, 64, {"Y"}, [](int, int, int) { return 5.f; });
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                            "  - {id: depth, type: Read, file: " + depth + "}\n"
                            "  - {id: film, type: ToFilmSpace, in: plate}\n"
                            "  - {id: blur, type: Defocus, in: film, depth: depth, curve: {points: [[0, 0], [10, 22]]}}\n"
                            "  - {id: out, type: FromFilmSpace, in: blur}\n");
    const ImageBuffer out = renderNode(s, "out");
    EXPECT_GT(out.pixel(32 + 4, 32)[0], 0.5f);  // diameter 11: radius 5.5
    EXPECT_EQ(out.pixel(32 + 7, 32)[0], 0.f);
}

TEST(Defocus, ZPassesThroughUnblurred) {
    TempDir dir;
    Scene s = chainScene(texturedPlateWithDepth(dir), kDepthChain);
    const ImageBuffer in = renderNode(s, "plate");
    const ImageBuffer out = renderNode(s, "out");
    for (int y = 0; y < 130; ++y)
        for (int x = 0; x < 200; ++x) ASSERT_EQ(out.pixel(x, y)[3], in.pixel(x, y)[3]);
}

TEST(FilmSpace, RoundTripWithoutOpReturnsTheInput) {
    TempDir dir;
    const std::string plate = dir.file("ramp.exr");
    writeExr(plate, 64, 16, {"R", "G", "B", "A"}, [](int x, int y, int c) {
        return c == 3 ? 0.5f : std::pow(10.f, float(x) / 8.f - 4.f) * (1.f + 0.1f * float(c + y));
    });
    for (const char* curve : {"{gamma: 2.2}", "{gamma: 0.5}", "{points: [[0, 0], [0.5, 0.2], [1, 1], [4, 9]]}"}) {
        Scene s = chainScene(plate, std::string("  - {id: film, type: ToFilmSpace, in: plate, curve: ") + curve +
                                        "}\n  - {id: out, type: FromFilmSpace, in: film}\n");
        const ImageBuffer in = renderNode(s, "plate");
        const ImageBuffer out = renderNode(s, "out");
        for (size_t i = 0; i < in.pixelCount() * 4; ++i)
            ASSERT_NEAR(out.data()[i], in.data()[i], 2e-6f * std::fabs(in.data()[i]) + 1e-12f) << curve << " " << i;
    }
}

TEST(FilmSpace, FromFilmSpaceNeedsFilmInput) {
    EXPECT_THROW(
        {
            Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n  - {id: f, type: FromFilmSpace, in: c}\n");
            renderNode(s, "f");
        },
        Error);
}

}  // namespace

namespace {

TEST(Defocus, SceneCameraWithEverythingInFocusSkipsAndSaysSo) {
    TempDir dir;
    const std::string plate = dir.file("focus.exr");
    writeExr(plate, 64, 64, {"R", "G", "B", "Z"}, [](int x, int, int c) { return c == 3 ? 3.f + 0.001f * float(x) : 0.5f; });
    Scene s = sceneFromText("filmcomp: 1\nsettings: {camera: {focal_length_mm: 35, fstop: 8, focus_distance: 3, sensor_width_mm: 36}}\n"
                            "nodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                            "  - {id: blur, type: Defocus, in: plate, camera: scene}\n");
    RenderOptions o;
    o.settings.camera = s.settings.camera;
    Engine engine(s.graph, o);
    EXPECT_TRUE(sameBits(engine.render("blur"), renderNode(s, "plate")));
    const NodeStats& st = engine.stats().nodes.at("blur");
    EXPECT_EQ(st.skippedTiles, st.tiles);
    EXPECT_THAT(st.notes, ::testing::Contains(::testing::HasSubstr("within the depth of field")));
}

TEST(Defocus, SceneCameraIsRequiredForCameraScene) {
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: c, type: Constant, size: [8, 8]}\n"
                            "  - {id: z, type: Shuffle, in: c, channels: {R: R, G: G, B: B, Z: 1}}\n"
                            "  - {id: blur, type: Defocus, in: z, camera: scene}\n");
    EXPECT_THROW(renderNode(s, "blur"), Error);
}

}  // namespace

namespace {

TEST(Defocus, InFocusObjectsHideTheBlurBehindThem) {
    // A far light (depth 20, 31 px stain) beside an in-focus grey bar (depth 2, sharp) in front.
    TempDir dir;
    const std::string plate = dir.file("occlusion.exr");
    writeExr(plate, 96, 64, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        const bool bar = x >= 40 && x < 50;
        if (c == 3) return bar ? 2.f : 20.f;
        if (x == 30 && y == 32) return 50.f;
        return bar ? 0.1f : 0.f;
    });
    const std::string chain = "  - {id: film, type: ToFilmSpace, in: plate}\n"
                              "  - {id: blur, type: Defocus, in: film, curve: {points: [[2, 0], [20, 31]]}, OCC}\n"
                              "  - {id: out, type: FromFilmSpace, in: blur}\n";
    auto withOcclusion = [&](const std::string& occ) {
        std::string c = chain;
        c.replace(c.find("OCC"), 3, occ);
        return renderNode(sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n" + c), "out");
    };
    const ImageBuffer hidden = withOcclusion("occlusion: true");
    const ImageBuffer mixed = withOcclusion("occlusion: false");
    // The bar stays exactly its own grey where the light's hexagon (corner at +x, circumradius
    // 15.5) would reach it.
    for (int y = 30; y < 35; ++y)
        for (int x = 40; x < 44; ++x) {
            EXPECT_NEAR(hidden.pixel(x, y)[0], 0.1f, 1e-6f) << x << "," << y;
            EXPECT_GT(mixed.pixel(x, y)[0], 1.f) << x << "," << y;  // the paper: light swallows the bar
        }
    // In front of the bar nothing changes: the light still spreads over the dark at its own depth.
    EXPECT_NEAR(hidden.pixel(30 - 10, 32)[0], 50.f, 1e-3f);
}

}  // namespace

namespace {

TEST(Defocus, DepthRampTakesTheNearestOfTheLevels) {
    // Lights on a depth ramp, 16 levels over [0, 30] px (a 2 px step, coarse on purpose so that
    // banding would show): each light's stain is exactly the stain of the level nearest to its
    // curve diameter, never a level further away.
    TempDir dir;
    const std::string plate = dir.file("ramp.exr");
    const int n = 12, pitch = 40;
    auto depthOf = [](int i) { return 1.f + 0.77f * float(i); };  // curve: diameter = 30 (z - 1) / 9.47
    writeExr(plate, n * pitch, 41, {"R", "G", "B", "Z"}, [&](int x, int y, int c) {
        if (c == 3) return depthOf(x / pitch);
        return x % pitch == pitch / 2 && y == 20 ? 5.f : 0.f;
    });
    const double zFar = depthOf(n - 1);
    std::ostringstream curve;
    curve << "curve: {points: [[1, 0], [" << zFar << ", 30]]}, levels: 16, max_size: 30, occlusion: false, antialias: false";
    Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                            "  - {id: film, type: ToFilmSpace, in: plate}\n"
                            "  - {id: blur, type: Defocus, in: film, " + curve.str() + "}\n"
                            "  - {id: out, type: FromFilmSpace, in: blur}\n");
    const ImageBuffer out = renderNode(s, "out");
    const kernels::StainBank bank(filmcomp::hardcases::polygon(6), 30, 16);
    for (int i = 0; i < n; ++i) {
        const double diameter = 30.0 * (double(depthOf(i)) - 1) / (zFar - 1);
        const int level = bank.levelFor(diameter);
        EXPECT_LE(std::fabs(bank.diameter(level) - diameter), 1.0 + 1e-9) << "light " << i;  // half a 2 px step
        EXPECT_EQ(filmcomp::hardcases::litAround(out, i * pitch + pitch / 2, 20, 19),
                  filmcomp::hardcases::footprint(bank.stain(level)))
            << "light " << i << " diameter " << diameter;
    }
}

}  // namespace

namespace {

TEST(Defocus, OcclusionParametersAreChecked) {
    const std::string head = "filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n";
    EXPECT_THAT(filmcomp::testing::loadError(head + "  - {id: d, type: Defocus, in: c, size: 3, depth_layers: 0}\n"),
                ::testing::HasSubstr("node 'd': 'depth_layers': must be from 1 to 64"));
    EXPECT_THAT(filmcomp::testing::loadError(head + "  - {id: d, type: Defocus, in: c, size: 3, occlusion: maybe}\n"),
                ::testing::HasSubstr("test.yaml:4:55: node 'd': 'occlusion': expected true or false"));
}

}  // namespace
