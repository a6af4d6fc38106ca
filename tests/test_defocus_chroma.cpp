// Defocus per colour: chromatic aberration of the stain (`aperture: {chromatic_aberration: a}`) and
// colour aperture images (`aperture: {image: FILE, colour: true}`). The stains are checked
// against lattice counts of the shapes worked out here, not against the code's own output.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <cmath>
#include <string>
#include <vector>

using namespace filmcomp;
using namespace filmcomp::testing;

namespace {

Scene chainScene(const std::string& plate, const std::string& chain) {
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n" + chain);
}

// Film space: ToFilmSpace -> Defocus (params) -> FromFilmSpace, output "out".
std::string filmChain(const std::string& params) {
    return "  - {id: film, type: ToFilmSpace, in: plate}\n"
           "  - {id: blur, type: Defocus, in: film, " + params + "}\n"
           "  - {id: out, type: FromFilmSpace, in: blur}\n";
}
std::string ordinaryChain(const std::string& params) {
    return "  - {id: out, type: Defocus, in: plate, " + params + "}\n";
}

constexpr int kSide = 101, kCentre = 50;

// A single white light at the centre of a black frame.
std::string whiteLight(const TempDir& dir) {
    const std::string plate = dir.file("light.exr");
    writeExr(plate, kSide, kSide, {"R", "G", "B"}, [](int x, int y, int) { return x == kCentre && y == kCentre ? 1.f : 0.f; });
    return plate;
}

// Pixels whose channel c is lit (> threshold).
int litPixels(const ImageBuffer& b, int c, float threshold = 0) {
    int n = 0;
    for (size_t i = 0; i < b.pixelCount(); ++i) n += b.data()[i * size_t(b.channels()) + size_t(c)] > threshold;
    return n;
}

// The binary stain of a circle of `diameter`: the pixel offsets whose centre is inside it.
int discPixels(double diameter) {
    const double r = diameter / 2;
    int n = 0;
    for (int dy = -kCentre; dy <= kCentre; ++dy)
        for (int dx = -kCentre; dx <= kCentre; ++dx) n += dx * dx + dy * dy <= r * r;
    return n;
}

}  // namespace

// a = 0.2: R's stain is 1.2 x the source's 41 px, B's 0.8 x, G's the source's own.
TEST(DefocusChroma, RimsScaleRAndBStainsByTheAberration) {
    TempDir dir;
    const std::string plate = whiteLight(dir);
    const std::string params = "size: 41, antialias: false, aperture: {blades: 0, chromatic_aberration: 0.2}";
    for (bool film : {false, true}) {
        const ImageBuffer out = renderNode(chainScene(plate, film ? filmChain(params) : ordinaryChain(params)), "out");
        const double diameters[3] = {41 * 1.2, 41, 41 * 0.8};
        for (int c = 0; c < 3; ++c) {
            // The circle is 8 cubic arcs (within 3e-4 of its radius): a pixel or two of its rim may differ.
            const int expected = discPixels(diameters[c]);
            EXPECT_NEAR(litPixels(out, c), expected, 6) << "film " << film << " channel " << c;
        }
        EXPECT_NEAR(discPixels(41 * 1.2) / double(discPixels(41)), 1.44, 0.02);  // the areas scale by 1.2^2
        // Each colour's light stays its own: in film space a colour over its own stain's
        // exposure, so white inside B's disc, and no B on the rim between B's and G's.
        if (film) {
            EXPECT_NEAR(out.pixel(kCentre + 10, kCentre)[0], 1.f, 1e-4f);
            EXPECT_NEAR(out.pixel(kCentre + 10, kCentre)[2], 1.f, 1e-4f);
            EXPECT_NEAR(out.pixel(kCentre + 18, kCentre)[1], 1.f, 1e-4f);
            EXPECT_EQ(out.pixel(kCentre + 18, kCentre)[2], 0.f);
            EXPECT_NEAR(out.pixel(kCentre + 23, kCentre)[0], 1.f, 1e-4f);
            EXPECT_EQ(out.pixel(kCentre + 23, kCentre)[1], 0.f);
        }
    }
}

// Negative a swaps the rims: B's stain is the largest.
TEST(DefocusChroma, NegativeAberrationSwapsTheRims) {
    TempDir dir;
    const ImageBuffer out = renderNode(
        chainScene(whiteLight(dir), ordinaryChain("size: 41, antialias: false, aperture: {blades: 0, chromatic_aberration: -0.2}")),
        "out");
    EXPECT_NEAR(litPixels(out, 0), discPixels(41 * 0.8), 6);
    EXPECT_NEAR(litPixels(out, 2), discPixels(41 * 1.2), 6);
}

// On ordinary input the G pass is the plain scatter of G (and A): those channels are those of
// Defocus without the key, bit for bit, and chromatic_aberration: 0 is no key at all.
TEST(DefocusChroma, GreenAndAlphaAreThoseOfThePlainScatter) {
    TempDir dir;
    const std::string plate = dir.file("tex.exr");
    writeExr(plate, 90, 70, {"R", "G", "B", "A"}, [](int x, int y, int c) {
        return c == 3 ? 0.5f + 0.5f * float((x / 7 + y / 5) % 2) : float((x * 7 + y * 3 + c * 11) % 13) * 0.1f;
    });
    const std::string base = "size: 15, antialias: true, aperture: {blades: 6";
    const ImageBuffer plain = renderNode(chainScene(plate, ordinaryChain(base + "}")), "out");
    const ImageBuffer zero = renderNode(chainScene(plate, ordinaryChain(base + ", chromatic_aberration: 0}")), "out");
    const ImageBuffer chroma = renderNode(chainScene(plate, ordinaryChain(base + ", chromatic_aberration: 0.3}")), "out");
    EXPECT_TRUE(sameBits(plain, zero));
    int differ = 0;
    for (size_t i = 0; i < plain.pixelCount(); ++i) {
        const float* a = plain.data() + i * 4;
        const float* b = chroma.data() + i * 4;
        ASSERT_EQ(a[1], b[1]) << i;
        ASSERT_EQ(a[3], b[3]) << i;
        differ += a[0] != b[0];
    }
    EXPECT_GT(differ, int(plain.pixelCount()) / 4);
}

// A colour aperture image with three masks: R a full square, G a disc, B a horizontal bar of
// half the height. Each channel's stain of a 33 px light is its own mask's shape.
TEST(DefocusChroma, ColourApertureImageGivesEachChannelItsMask) {
    TempDir dir;
    const std::string mask = dir.file("mask.exr");
    // 64 x 64 cells over [-1, 1]^2; cell (i, j)'s centre at ((i + 0.5) / 32 - 1, ...).
    writeExr(mask, 64, 64, {"R", "G", "B"}, [](int x, int y, int c) {
        const double u = (x + 0.5) / 32 - 1, v = (y + 0.5) / 32 - 1;
        if (c == 0) return 1.f;
        if (c == 1) return u * u + v * v <= 1 ? 1.f : 0.f;
        return std::fabs(v) < 0.5 ? 1.f : 0.f;
    });
    const std::string params = "size: 33, antialias: false, aperture: {image: " + mask + ", colour: true}";
    for (bool film : {false, true}) {
        const ImageBuffer out = renderNode(chainScene(whiteLight(dir), film ? filmChain(params) : ordinaryChain(params)), "out");
        // Offset d maps to d * 2 / 33 of the unit square: |dx|, |dy| <= 16 are inside it.
        EXPECT_EQ(litPixels(out, 0), 33 * 33) << film;
        // |dy| * 2 / 33 < 0.5: |dy| <= 8, 17 rows.
        EXPECT_EQ(litPixels(out, 2), 17 * 33) << film;
        // The disc of the mask's cells: within a cell (1/32) of the lattice disc of diameter 33.
        EXPECT_NEAR(litPixels(out, 1), discPixels(33), 2 * M_PI * 16.5 * 33 / 64) << film;
        EXPECT_GT(out.pixel(kCentre + 15, kCentre - 15)[0], 0.f);
        EXPECT_EQ(out.pixel(kCentre + 15, kCentre - 15)[1], 0.f);
        EXPECT_EQ(out.pixel(kCentre, kCentre - 14)[2], 0.f);
        EXPECT_GT(out.pixel(kCentre, kCentre - 14)[1], 0.f);
        EXPECT_GT(out.pixel(kCentre + 16, kCentre + 8)[2], 0.f);
    }
}

// Per-colour stains from a depth, with blended levels, cat's eye cuts and occlusion layers: the
// result is the same for every tile size and thread count.
TEST(DefocusChroma, TileSizeAndThreadCountChangeNoBit) {
    TempDir dir;
    const std::string plate = dir.file("depth.exr");
    writeExr(plate, 130, 90, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return 1.f + float((x / 9 + y / 13) % 9);
        return (x * 5 + y * 3) % 37 == 0 ? 7.f : 0.1f * float((x + 2 * y + c) % 5);
    });
    const std::string mask = dir.file("mask.exr");
    writeExr(mask, 32, 32, {"R", "G", "B"}, [](int x, int y, int c) { return (x - 16) * (x - 16) + (y - 16) * (y - 16) < 200 - 60 * c ? 1.f : 0.f; });
    for (const std::string& aperture : std::vector<std::string>{"{blades: 7, cats_eye: 0.5, chromatic_aberration: 0.25}",
                                                                 "{image: " + mask + ", colour: true, chromatic_aberration: -0.1}"}) {
        Scene s = chainScene(plate, filmChain("antialias: true, curve: {points: [[1, 0], [5, 4], [9, 21]]}, aperture: " + aperture));
        const ImageBuffer reference = renderNode(s, "out", 1, 128);
        for (int threads : {1, 2})
            for (int tile : {16, 48})
                EXPECT_TRUE(sameBits(reference, renderNode(s, "out", threads, tile))) << aperture << " " << threads << "/" << tile;
    }
}
