// Defocus's `aperture: {profile: ...}` through the engine: a single light's stain carries the
// profile's brightness, and the output stays the same for every tiling and thread count.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/kernels/stain_profile.h"

#include <cmath>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

Scene filmScene(const std::string& plate, const std::string& defocusParams) {
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate +
                         "}\n  - {id: film, type: ToFilmSpace, in: plate}\n  - {id: blur, type: Defocus, in: film, " +
                         defocusParams + "}\n  - {id: out, type: FromFilmSpace, in: blur}\n");
}

// In film space the light's weight channel film.L arrives at each stain pixel as L * w: with
// energy stains L * w / (sum of w). So its ratio between two pixels is the profile's, by hand:
// [[0, 0.25], [1, 1]] is 0.25 + 0.75 r, rounded to 1 / kProfileSteps.
TEST(Defocus, ProfileWeighsASingleLightsStain) {
    TempDir dir;
    const std::string plate = dir.file("dot.exr");
    writeExr(plate, 121, 121, {"R", "G", "B"}, [](int x, int y, int) { return x == 60 && y == 60 ? 5.f : 0.f; });
    for (const char* stain : {"binary", "energy"}) {
        Scene s = filmScene(plate, std::string("size: 101, antialias: false, stain: ") + stain +
                                       ", aperture: {blades: 0, profile: [[0, 0.25], [1, 1]]}");
        const ImageBuffer blur = renderNode(s, "blur");
        ASSERT_EQ(blur.channels(), 4);
        const int L = 3;  // ToFilmSpace appends film.L to R, G, B
        const double centre = blur.pixel(60, 60)[L];
        ASSERT_GT(centre, 0);
        const double steps = kernels::kProfileSteps;
        for (int dx : {12, 25, 38, 48}) {
            const double r = dx / 50.5, w = std::round((0.25 + 0.75 * r) * steps) / steps;
            EXPECT_NEAR(blur.pixel(60 + dx, 60)[L] / centre, w / 0.25, 1e-5) << stain << " dx " << dx;
            EXPECT_NEAR(blur.pixel(60, 60 - dx)[L] / centre, w / 0.25, 1e-5) << stain << " dy " << dx;
        }
        // The colour is the light's everywhere it arrives: the profile weighs, it does not tint.
        const ImageBuffer out = renderNode(s, "out");
        EXPECT_NEAR(out.pixel(100, 60)[0], 5.f, 5e-4f) << stain;
    }
}

TEST(Defocus, ProfileChangesNoBitWithTileSizeOrThreads) {
    TempDir dir;
    const std::string plate = dir.file("textured.exr");
    writeExr(plate, 160, 110, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 1.0f + 9.0f * float(x) / 160.f + float(y % 7) * 0.3f;
        const bool light = (x * 13 + y * 7) % 97 == 0;
        return light ? 20.f + float(c) : 0.05f + 0.02f * float((x / 9 + y / 5 + c) % 5);
    });
    for (const char* aperture : {"{blades: 6, profile: rim, cats_eye: 0.7}", "{blades: 0, aspect: 1.5, inner_radius: 0.3, profile: soft}"}) {
        Scene s = filmScene(plate, std::string("antialias: true, camera: {focal_length_mm: 50, fstop: 1.4, "
                                               "focus_distance: 4, sensor_width_mm: 36}, aperture: ") + aperture);
        const ImageBuffer reference = renderNode(s, "out", 1, 128);
        for (int threads : {1, 2})
            for (int tile : {32, 64})
                EXPECT_TRUE(sameBits(reference, renderNode(s, "out", threads, tile))) << aperture << " " << threads << "/" << tile;
    }
}

}  // namespace
