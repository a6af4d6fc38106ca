// Defocus quality: fast (issue 16): the stains of large diameters scattered through their
// outline's edges. Its accuracy against exact is in tests/quality/test_quality_levels.cpp; here:
// the same bits for any tiling with every stain variant it takes, light on each pixel once, and
// errors for what it cannot honour.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

// Texture with lights, Z from 0.8 (near, in front of a lens's focus) to 9 m.
std::string plateWithDepth(const TempDir& dir) {
    const std::string plate = dir.file("plate.exr");
    writeExr(plate, 230, 150, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 0.8f + 8.2f * float(x) / 229.f + float(y % 5) * 0.05f;
        const bool light = (x * 13 + y * 7) % 89 == 0;
        return light ? 30.f + 4.f * float(c) : 0.04f + 0.02f * float((x / 7 + y / 5 + c) % 5);
    });
    return plate;
}

Scene fastScene(const std::string& plate, const std::string& defocus) {
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                         "  - {id: film, type: ToFilmSpace, in: plate}\n"
                         "  - {id: blur, type: Defocus, in: film, quality: fast, " + defocus + "}\n"
                         "  - {id: out, type: FromFilmSpace, in: blur}\n");
}

TEST(DefocusFast, TileSizeAndThreadsChangeNoBit) {
    TempDir dir;
    const std::string plate = plateWithDepth(dir);
    const std::string mask = dir.file("mask.exr");
    // A ring: a mask aperture's edges are all vertical, and it has a hole.
    writeExr(mask, 21, 21, {"Y"}, [](int x, int y, int) {
        const float r = std::hypot(float(x) - 10.f, float(y) - 10.f);
        return r < 10.5f && r > 4.f ? 1.f : 0.f;
    });
    const char* variants[] = {
        "curve: {points: [[1, 50], [3, 0], [9, 60]]}",
        // A thin lens: in front of the focus the stains are point-reflected (flipped outlines).
        "camera: {focal_length_mm: 50, fstop: 1.4, focus_distance: 3, sensor_width_mm: 24}, "
        "aperture: {blades: 5, rotation: 20, chromatic_aberration: 0.2, inner_radius: 0.3}",
        "occlusion: false, curve: {points: [[1, 0], [9, 70]]}, aperture: {blades: 0, aspect: 0.6}",
    };
    for (std::string v : variants) {
        const Scene s = fastScene(plate, v);
        const ImageBuffer base = renderNode(s, "out", 1, 128);
        for (int threads : {1, 2})
            for (int tile : {16, 48, 256}) EXPECT_TRUE(sameBits(base, renderNode(s, "out", threads, tile))) << v << ", " << tile;
    }
    const Scene masked = fastScene(plate, "curve: {points: [[1, 0], [9, 60]]}, aperture: {image: " + mask + "}");
    EXPECT_TRUE(sameBits(renderNode(masked, "out", 1, 32), renderNode(masked, "out", 2, 256)));
}

TEST(DefocusFast, ALightOnBlackLightsEachPixelOnceOrNot) {
    // Over black, film space gives every lit pixel the light's own values: a pixel lit twice or
    // -1 times (a crossing a pixel off reversing a narrow span) would show as another value. The
    // light is dimmer than a highlight (luminance 1), whose spans fast keeps.
    TempDir dir;
    const std::string plate = dir.file("light.exr");
    writeExr(plate, 200, 200, {"R", "G", "B"}, [](int x, int y, int c) { return x == 97 && y == 103 ? 0.5f + 0.2f * float(c) : 0.f; });
    for (const char* aperture : {"{blades: 5, rotation: 33}", "{blades: 3, rotation: 90, inner_radius: 0.2}", "{blades: 0}"}) {
        const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                                      "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                      "  - {id: blur, type: Defocus, in: film, quality: fast, size: 151, aperture: " +
                                      std::string(aperture) + "}\n");
        const ImageBuffer film = renderNode(s, "film");
        const ImageBuffer out = renderNode(s, "blur");
        int lit = 0;
        for (int y = 0; y < 200; ++y)
            for (int x = 0; x < 200; ++x)
                for (int c = 0; c < out.channels(); ++c) {
                    const float v = out.pixel(x, y)[c];
                    // A channel is rounded to within 2^-17 of itself (ExactAccumulator::splatOutline).
                    const float light = film.pixel(97, 103)[c];
                    ASSERT_TRUE(v == 0 || std::fabs(v - light) <= light / 131072) << aperture << " at " << x << ", " << y << " channel " << c << ": " << v << " not " << film.pixel(97, 103)[c];
                    lit += c == 0 && v != 0;
                }
        EXPECT_GT(lit, 3000) << aperture;
    }
}

TEST(DefocusFast, TinyAndDenormalChannelsBesideOrdinaryOnesKeepTheirValue) {
    // A pixel's channels go in the band of its largest only where that band holds them to 2^16
    // quanta: 1e-30 and a denormal beside 0.9 keep bands of their own, so a flat ordinary image
    // (divided by the coverage that arrived) stays flat in every channel, the denormal to a few of
    // its units (the division by the coverage rounds it).
    TempDir dir;
    const std::string plate = dir.file("flat.exr");
    const float values[3] = {0.9f, 1e-30f, 3e-41f};
    writeExr(plate, 160, 120, {"R", "G", "B", "Z"}, [&](int x, int, int c) { return c == 3 ? 1.f + 8.f * float(x) / 159.f : values[c]; });
    const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                                  "  - {id: blur, type: Defocus, in: plate, quality: fast, curve: {points: [[1, 0], [9, 90]]}}\n");
    const ImageBuffer out = renderNode(s, "blur");
    for (int y = 0; y < 120; ++y)
        for (int x = 0; x < 160; ++x)
            for (int c = 0; c < 3; ++c) ASSERT_NEAR(out.pixel(x, y)[c], values[c], values[c] * 1e-5f + 1e-44f) << x << ", " << y << " channel " << c;
}

TEST(DefocusFast, WhatItCannotHonourIsAnError) {
    TempDir dir;
    const std::string plate = plateWithDepth(dir);
    const std::string head = "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n";
    const auto error = [&](const std::string& params) {
        return filmcomp::testing::loadError(head + "  - {id: d, type: Defocus, in: plate, quality: fast, " + params + "}\n");
    };
    EXPECT_THAT(error("size: 30, antialias: true"), ::testing::AllOf(::testing::HasSubstr("test.yaml:4:"),
                                                                     ::testing::HasSubstr("antialias: true needs quality: exact")));
    EXPECT_THAT(error("size: 30, aperture: {blades: 6, profile: rim}"), ::testing::HasSubstr("a profile needs quality: exact"));
    EXPECT_THAT(error("size: 30, aperture: {blades: 6, cats_eye: 0.5}"), ::testing::HasSubstr("cats_eye needs quality: exact"));
    EXPECT_THAT(error("size: 30, vectors: plate"), ::testing::HasSubstr("motion along vectors needs quality: exact"));
    // What it takes loads.
    EXPECT_EQ(error("size: 30, aperture: {blades: 7, roundness: 0.4, aspect: 0.5, chromatic_aberration: 0.1}"), "");
}

}  // namespace
