// Defocus with motion vectors: each source's stain swept along the path it travels while the
// shutter is open (docs/defocus_motion.md). Checked against hand-counted capsules, plain Defocus
// where nothing moves, and the tiling.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/kernels/swept_stain.h"
#include "nodes/kernels/segment.h"

#include <algorithm>
#include <cmath>
#include <string>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

constexpr int kW = 101, kH = 81, kCx = 50, kCy = 40;

// One light of value 1 at (kCx, kCy) on black, and constant vectors (u, v).
std::string lightScene(const TempDir& dir, float u, float v, const std::string& defocus) {
    const std::string plate = dir.file("light.exr"), vectors = dir.file("vec.exr");
    writeExr(plate, kW, kH, {"R", "G", "B"}, [](int x, int y, int) { return x == kCx && y == kCy ? 1.f : 0.f; });
    writeExr(vectors, kW, kH, {"u", "v"}, [&](int, int, int c) { return c == 0 ? u : v; });
    return "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n  - {id: vec, type: Read, file: " +
           vectors + "}\n  - {id: out, type: Defocus, in: plate, vectors: vec, " + defocus + "}\n";
}

// A 21 px disc (binary: offsets within 10.5 px) moving 40 px per frame to the right through the
// default shutter [-0.25, 0.25]: the path covers the 20 offsets -10 ... 9 (half-open, like every
// span), so the disc is laid 20 times. On the centre row the disc spans dx -10 ... 10, so the
// pixel at offset x receives #{p in [-10, 9] : |x - p| <= 10} of the 20.
TEST(DefocusMotion, SingleLightSweepsTheDiscIntoACapsule) {
    TempDir dir;
    const ImageBuffer out = renderNode(
        sceneFromText(lightScene(dir, 40, 0, "size: 21, antialias: false, aperture: {blades: 0}")), "out");
    const float centre = out.pixel(kCx, kCy)[0];
    ASSERT_GT(centre, 0.f);
    for (int x = -30; x <= 30; ++x) {
        int count = 0;
        for (int p = -10; p <= 9; ++p) count += std::abs(x - p) <= 10;
        // Ordinary input is normalised by the total coverage, a constant in the interior: so the
        // ratio to the centre (which all 20 reach) is the count's share, to the 2^-16 rounding.
        EXPECT_NEAR(out.pixel(kCx + x, kCy)[0] / centre, count / 20.0, 2e-5) << "offset " << x;
    }
    // The disc reaches 10 rows up and down (10 / 10.5 inside, 11 / 10.5 outside), all along.
    for (int dy : {-10, 10}) EXPECT_GT(out.pixel(kCx, kCy + dy)[0], 0.f);
    for (int dy : {-11, 11}) EXPECT_EQ(out.pixel(kCx, kCy + dy)[0], 0.f);
    // The capsule: each of the disc's 21 rows widened by the 19 further path pixels, so its
    // pixels are the disc's lattice points (x^2 + y^2 <= 10.5^2; none lies within 1% of the
    // circle) plus 21 x 19; near the stadium's area pi r^2 + 2 r L = 766.
    int disc = 0;
    for (int y = -11; y <= 11; ++y)
        for (int x = -11; x <= 11; ++x) disc += x * x + y * y <= 10.5 * 10.5;
    int lit = 0;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) lit += out.pixel(x, y)[0] > 0.f;
    EXPECT_EQ(lit, disc + 21 * 19);
    EXPECT_NEAR(lit, M_PI * 10.5 * 10.5 + 21 * 20, 25);
}

// +v is up on screen, and [0, 0.5] puts the path ahead: 20 px up, so the capsule reaches from
// 10 px below the light to about 29 above it, and no farther down.
TEST(DefocusMotion, VerticalMotionGoesUpAndFollowsTheShutter) {
    TempDir dir;
    const ImageBuffer out = renderNode(
        sceneFromText(lightScene(dir, 0, 40, "size: 21, antialias: false, aperture: {blades: 0}, shutter: [0, 0.5]")),
        "out");
    int top = kH, bottom = -1;
    for (int y = 0; y < kH; ++y)
        if (out.pixel(kCx, y)[0] > 0.f) top = std::min(top, y), bottom = std::max(bottom, y);
    EXPECT_EQ(bottom - kCy, 10);
    EXPECT_EQ(top - kCy, -29);
}

// The kernel alone: a 1-pixel stain swept along a path is the path, each pixel 1 / n.
TEST(DefocusMotion, IdentityStainSweptIsThePath) {
    const kernels::Stain path = kernels::segmentStain(-4, 0, 4, 0, [](double) { return 1.0f; });
    ASSERT_EQ(path.pixelCount, 8);
    const kernels::Stain s = kernels::sweptStain(kernels::identityStain(), path);
    EXPECT_EQ(s.pixelCount, 8);
    ASSERT_EQ(s.spans.size(), 1u);
    EXPECT_EQ(s.spans[0].x0, -4);
    EXPECT_EQ(s.spans[0].x1, 4);
    EXPECT_EQ(s.spans[0].weight, 0.125f);
    EXPECT_EQ(s.weightSum, 1.0);
}

// A textured plate with depth, and vectors: a fast band (u, v) in the middle, still elsewhere.
struct MovingPlate {
    std::string head;  // the scene's first lines: Read plate, Read vec, ToFilmSpace film
};
MovingPlate movingPlate(const TempDir& dir, float u, float v) {
    const std::string plate = dir.file("textured.exr"), vectors = dir.file("vec.exr");
    writeExr(plate, 160, 110, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 1.0f + 9.0f * float(x) / 160.f + float(y % 7) * 0.3f;
        const bool light = (x * 13 + y * 7) % 97 == 0;
        return light ? 20.f + float(c) : 0.05f + 0.02f * float((x / 9 + y / 5 + c) % 5);
    });
    writeExr(vectors, 160, 110, {"u", "v"}, [&](int x, int y, int c) {
        const bool moving = x > 50 && x < 110 && y > 30 && y < 80;
        return moving ? (c == 0 ? u : v) : 0.f;
    });
    return {"filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n  - {id: vec, type: Read, file: " +
            vectors + "}\n  - {id: film, type: ToFilmSpace, in: plate}\n"};
}

const std::string kCurve = "type: Defocus, in: film, curve: {points: [[1, 0], [4, 3], [7, 19], [10, 27]]}";
const std::string kDefocus = kCurve + ", aperture: {blades: 7, rotation: 11, roundness: 0.3}";

// Paths under a pixel are no motion: the render is plain Defocus's, bit for bit.
TEST(DefocusMotion, ZeroAndSubPixelMotionIsPlainDefocus) {
    TempDir dir;
    for (float speed : {0.f, 1.5f}) {  // 1.5 px per frame over half a frame: 0.75 px
        const MovingPlate m = movingPlate(dir, speed, -speed);
        const ImageBuffer plain = renderNode(sceneFromText(m.head + "  - {id: out, " + kDefocus + "}\n"), "out");
        const ImageBuffer joint =
            renderNode(sceneFromText(m.head + "  - {id: out, " + kDefocus + ", vectors: vec}\n"), "out");
        EXPECT_TRUE(sameBits(plain, joint)) << speed;
    }
}

// Far from anything moving (beyond the largest swept stain), a moving band changes no pixel.
TEST(DefocusMotion, StillSourcesKeepTheirPlainStains) {
    TempDir dir;
    const MovingPlate m = movingPlate(dir, 30, 10);
    const ImageBuffer plain = renderNode(sceneFromText(m.head + "  - {id: out, " + kDefocus + "}\n"), "out");
    const ImageBuffer joint = renderNode(sceneFromText(m.head + "  - {id: out, " + kDefocus + ", vectors: vec}\n"), "out");
    int differ = 0, differFar = 0;
    for (int y = 0; y < 110; ++y)
        for (int x = 0; x < 160; ++x) {
            const bool same = std::equal(plain.pixel(x, y), plain.pixel(x, y) + plain.channels(), joint.pixel(x, y));
            // The band [51, 109] x [31, 79], its stains up to 27 px and paths 8 px: 22 px beyond it is still.
            const bool far = x < 51 - 23 || x > 109 + 23 || y < 31 - 23 || y > 79 + 23;
            differ += !same;
            differFar += !same && far;
        }
    EXPECT_GT(differ, 1000);
    EXPECT_EQ(differFar, 0);
}

TEST(DefocusMotion, TileSizeAndThreadCountChangeNoBit) {
    TempDir dir;
    const MovingPlate m = movingPlate(dir, 24, 9);
    for (const std::string& params : {kDefocus, kDefocus + ", antialias: true, depth_edges: nearest",
                                     std::string("type: Defocus, in: film, curve: {points: [[1, 0], [4, 3], [10, 40]]}, quality: multires, "
                                                     "aperture: {blades: 0, cats_eye: 0.5}"),
                                     // A lens: stains in front of the focal plane are flipped.
                                     std::string("type: Defocus, in: film, antialias: true, camera: {focal_length_mm: 50, "
                                                 "fstop: 0.7, focus_distance: 4, sensor_width_mm: 36}")}) {
        const Scene s = sceneFromText(m.head + "  - {id: out, " + params + ", vectors: vec}\n");
        const ImageBuffer reference = renderNode(s, "out", 1, 128);
        for (int threads : {1, 2})
            for (int tile : {16, 32, 256})
                EXPECT_TRUE(sameBits(reference, renderNode(s, "out", threads, tile))) << params << " " << threads << "/" << tile;
    }
}

}  // namespace

namespace {

// camera: scene takes the scene camera's shutter too, unless the node gives its own.
TEST(DefocusMotion, SceneCameraGivesTheShutter) {
    TempDir dir;
    const MovingPlate m = movingPlate(dir, 24, 9);
    const std::string lens = "focal_length_mm: 50, fstop: 0.7, focus_distance: 4, sensor_width_mm: 36";
    const auto scene = [&](const std::string& settings, const std::string& params) {
        std::string head = m.head;
        head.insert(head.find("nodes:"), "settings: {camera: {" + lens + settings + "}}\n");
        const Scene s = sceneFromText(head + "  - {id: out, type: Defocus, in: film, vectors: vec, " + params + "}\n");
        RenderOptions o = filmcomp::testing::isolatedOptions(0, 128);
        o.settings.camera = s.settings.camera;
        return Engine(s.graph, o).render("out");
    };
    const ImageBuffer given = scene("", "camera: {" + lens + "}, shutter: [0, 0.5]");
    EXPECT_TRUE(sameBits(given, scene(", shutter: [0, 0.5]", "camera: scene")));
    EXPECT_FALSE(sameBits(given, scene("", "camera: scene")));  // the default [-0.25, 0.25]
    EXPECT_TRUE(sameBits(given, scene(", shutter: [-1, 1]", "camera: scene, shutter: [0, 0.5]")));
}

}  // namespace
