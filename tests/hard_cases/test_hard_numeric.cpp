// Hard numeric cases 1-7 of docs/hard_cases.md: black, near-zero and denormal values, HDR
// spikes, long rows under heavy overlap, NaN/Inf, negative colour and extreme film curves, each
// through ToFilmSpace -> op -> FromFilmSpace for every op of the scatter core.
#include "tests/hard_cases/hard_case_util.h"

#include "nodes/kernels/film_curve.h"
#include "nodes/non_finite.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <limits>
#include <sstream>

using namespace filmcomp;
using namespace filmcomp::hardcases;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// ---- 1. Black -------------------------------------------------------------------------------

TEST(HardCase, AllBlackImageStaysExactlyBlack) {
    TempDir dir;
    const std::string black = plate(dir, "black.exr", 64, 48, {"R", "G", "B", "A"}, [](int, int, int) { return 0.f; });
    std::vector<Op> ops = scatterOps(31);
    ops.push_back({"Flare (everything emits)", "type: Flare, threshold: -1, length: 15, glow: {size: 9, gain: 0.5}"});
    ops.push_back({"Defocus energy", "type: Defocus, size: 31, stain: energy"});
    for (const Op& op : ops) {
        const Scene s = filmScene(black, op);
        for (const char* id : {"op", "out", "plain"}) {
            const ImageBuffer b = render(s, id, 0, 32);
            for (size_t i = 0; i < b.pixelCount() * size_t(b.channels()); ++i)
                ASSERT_EQ(b.data()[i], 0.f) << op.name << " node " << id << " value " << i;
        }
    }
}

TEST(HardCase, BlackRegionsStayBlackAndLightSwallowsBlack) {
    // Left half black, right half orange: in film space black has no weight, so every pixel is
    // either untouched black (no light reached it) or exactly the light's colour; never grey.
    TempDir dir;
    const float colour[3] = {0.6f, 0.3f, 0.1f};
    const std::string p = plate(dir, "half.exr", 96, 64, {"R", "G", "B"},
                                [&](int x, int, int c) { return x >= 48 ? colour[c] : 0.f; });
    for (const Op& op : {Op{"Defocus", "type: Defocus, size: 21"}, Op{"MotionBlur", "type: MotionBlur, length: 21, angle: 0"},
                         Op{"Defocus circle energy", "type: Defocus, size: 21, aperture: {blades: 0}, stain: energy"}}) {
        const ImageBuffer out = render(filmScene(p, op), "out", 0, 16);
        int black = 0, lit = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 96; ++x) {
                const float* px = out.pixel(x, y);
                if (x < 48 - 11) {
                    for (int c = 0; c < 3; ++c) ASSERT_EQ(px[c], 0.f) << op.name << " far from the light at " << x << "," << y;
                }
                if (px[0] == 0.f && px[1] == 0.f && px[2] == 0.f) {
                    ++black;
                    continue;
                }
                ++lit;
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(px[c], colour[c], 2e-6f * colour[c]) << op.name << " at " << x << "," << y << " c" << c;
            }
        EXPECT_GT(black, 37 * 64) << op.name;
        EXPECT_GT(lit, 48 * 64) << op.name;  // the light spread into the black
    }
}

// ---- 2. Near-zero and denormal values -----------------------------------------------------

TEST(HardCase, NearZeroLuminanceBesideNormalValues) {
    // Stripes 40 px wide of tiny grey values beside 0.5; Defocus 9 px (reach 4).
    TempDir dir;
    const float stripes[] = {1e-30f, 1e-24f, 1e-18f, 1e-12f, 1e-9f, 1e-7f, 0.5f, 1e-30f};
    const int n = 8, w = 40;
    const std::string p = plate(dir, "tiny.exr", n * w, 24, {"R", "G", "B"}, [&](int x, int, int) { return stripes[x / w]; });
    const kernels::Stain stain = defocusStain(9);
    for (const Op& op : {Op{"Defocus", "type: Defocus, size: 9, antialias: false"}, Op{"MotionBlur", "type: MotionBlur, length: 9"}}) {
        const Scene s = filmScene(p, op);
        const ImageBuffer out = render(s, "out");
        const ImageBuffer film = render(s, "op");
        const ImageBuffer source = render(s, "film");
        ASSERT_TRUE(allFinite(out)) << op.name;
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < n * w; ++x) {
                const float v = stripes[x / w];
                const float* px = out.pixel(x, y);
                const bool interior = x % w >= 5 && x % w < w - 5;
                // Within reach of the 0.5 stripe: the bright light swallows the near-black.
                const bool nearBright = x >= 6 * w - 4 && x < 7 * w + 4;
                for (int c = 0; c < 3; ++c) {
                    ASSERT_GE(px[c], 0.f) << op.name << " at " << x << "," << y;
                    if (nearBright) {
                        ASSERT_NEAR(px[c], 0.5f, 1e-5f) << op.name << " at " << x << "," << y;
                    } else if (interior) {
                        // A film value L * F(v) that is a normal float comes back to 1e-5; smaller
                        // ones underflow towards 0 but never above v.
                        const double filmValue = double(v) * std::pow(double(v), 2.2);
                        if (filmValue >= FLT_MIN) {
                            ASSERT_NEAR(px[c], v, 1e-5 * v) << op.name << " stripe " << v << " at " << x;
                        } else {
                            ASSERT_LE(px[c], v * (1 + 1e-5)) << op.name << " stripe " << v << " at " << x;
                        }
                    }
                }
                // The banded fixed point keeps 1e-30 exact beside 0.5: film.L of a Defocus stripe
                // interior is exactly (pixel count) x (the source's film.L), to float rounding.
                if (interior && op.name == "Defocus" && y >= 5 && y < 19) {
                    const float sourceL = source.pixel(x, y)[3];
                    ASSERT_NEAR(film.pixel(x, y)[3], double(sourceL) * double(stain.pixelCount),
                                1e-6 * double(sourceL) * double(stain.pixelCount))
                        << "stripe " << v << " at " << x << "," << y;
                }
            }
    }
}

TEST(HardCase, DenormalInputsGiveFiniteResults) {
    TempDir dir;
    // Denormal floats (below FLT_MIN = 1.2e-38), the smallest one, a negative one, beside 0.5.
    const float stripes[] = {1e-40f, 1e-44f, std::numeric_limits<float>::denorm_min(), -1e-40f, 0.5f, 1e-40f};
    const int n = 6, w = 30;
    const std::string p = plate(dir, "denormal.exr", n * w, 20, {"R", "G", "B"}, [&](int x, int, int) { return stripes[x / w]; });
    // Gamma 0.1 keeps the film colour of a denormal non-zero (1e-40^1.1 = 1e-44), so only the
    // FLT_MIN rule of FromFilmSpace makes such a pixel black instead of a rounding-noise ratio.
    for (const std::string curve : {"", "curve: {gamma: 0.1}"})
    for (Op op : scatterOps(9)) {
        op.name += curve.empty() ? "" : " gamma 0.1";
        const Scene s = filmScene(p, op, curve);
        const ImageBuffer out = render(s, "out");
        const ImageBuffer plain = render(s, "plain");
        ASSERT_TRUE(allFinite(out)) << op.name;
        ASSERT_TRUE(allFinite(plain)) << op.name;
        for (int y = 0; y < 20; ++y)
            for (int x = 0; x < n * w; ++x) {
                const bool nearBright = x >= 4 * w && x < 5 * w;  // the bright stripe itself
                const bool onlyDenormals = !(x >= 4 * w - 10 && x < 5 * w + 10);
                for (int c = 0; c < 3; ++c) {
                    const float v = out.pixel(x, y)[c];
                    ASSERT_GE(v, 0.f) << op.name << " at " << x;
                    // film.L below FLT_MIN: "nothing but black arrived", exactly black.
                    if (onlyDenormals) { ASSERT_EQ(v, 0.f) << op.name << " at " << x; }
                    if (nearBright) { ASSERT_NEAR(v, 0.5f, 1e-6f) << op.name << " at " << x; }
                    // Ordinary images: an average of the inputs, so within their range.
                    const float q = plain.pixel(x, y)[c];
                    if (op.name.rfind("Flare", 0) != 0) {
                        ASSERT_GE(q, -1e-40f * (1 + 1e-3f) - 1.5e-45f) << op.name << " plain at " << x;
                        ASSERT_LE(q, 0.5f * (1 + 1e-6f)) << op.name << " plain at " << x;
                    }
                }
            }
    }
}

// ---- 3. HDR spikes ---------------------------------------------------------------------------

TEST(HardCase, HdrSpikesLeaveNoResidueOutsideTheirStain) {
    // 65504 (half max) and 1e30 on a 1e-3 background, stain 200 px: outside the stains the
    // result is bit for bit the result without the spikes (the +q/-q of every span cancel
    // exactly), and it is the background to 1e-6; inside, nothing negative, nothing infinite.
    TempDir dir;
    const int W = 480, H = 240;
    const int ax = 120, ay = 120, bx = 360, by = 120;
    auto background = [](int, int, int) { return 1e-3f; };
    const std::string spiky = plate(dir, "spiky.exr", W, H, {"R", "G", "B"}, [&](int x, int y, int c) {
        if (x == ax && y == ay) return 65504.f;
        if (x == bx && y == by) return 1e30f;
        return background(x, y, c);
    });
    const std::string flat = plate(dir, "flat.exr", W, H, {"R", "G", "B"}, background);
    const auto stainSet = footprint(defocusStain(200));
    // At gamma 2.2 a grey pixel's largest film value is c^3.2: 1e30 is darkened to 1e30^(1/3.2).
    const double darkened = std::pow(1e30, 1 / 3.2);

    // quality: fast: the spikes (highlights) keep their spans, the background goes through
    // outlines, whose +q / -q cancel as exactly.
    for (const Op& op : {Op{"Defocus", "type: Defocus, size: 200, antialias: false"},
                         Op{"Defocus fast", "type: Defocus, size: 200, quality: fast"},
                         Op{"MotionBlur", "type: MotionBlur, length: 200, angle: 20"},
                         Op{"Flare", "type: Flare, threshold: 100, length: 100, streaks: 5, glow: {size: 41, gain: 0.3}"}}) {
        const bool defocus = op.name == "Defocus";
        for (const char* id : {"out", "plain"}) {
            const bool film = std::string(id) == "out";
            const ImageBuffer with = render(filmScene(spiky, op), id);
            const ImageBuffer without = render(filmScene(flat, op), id);
            ASSERT_TRUE(allFinite(with)) << op.name << " " << id;
            long long touched = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    const bool inA = defocus ? stainSet.count({x - ax, y - ay}) > 0 : std::abs(x - ax) <= 100 && std::abs(y - ay) <= 100;
                    const bool inB = defocus ? stainSet.count({x - bx, y - by}) > 0 : std::abs(x - bx) <= 100 && std::abs(y - by) <= 100;
                    const float* px = with.pixel(x, y);
                    for (int c = 0; c < 3; ++c) ASSERT_GE(px[c], 0.f) << op.name << " " << id << " at " << x << "," << y;
                    if (!inA && !inB) {
                        ASSERT_TRUE(samePixelBits(with, without, x, y)) << op.name << " " << id << " residue at " << x << "," << y;
                        ASSERT_NEAR(px[0], 1e-3f, 1e-9f) << op.name << " " << id << " at " << x << "," << y;
                        continue;
                    }
                    if (!samePixelBits(with, without, x, y)) ++touched;
                    if (film && defocus) {
                        // The spike swallows the background around it (binary stains).
                        if (inA) { ASSERT_GT(px[0], 60000.f) << "at " << x << "," << y; }
                        if (inA) { ASSERT_LE(px[0], 65504.f * (1 + 1e-6f)) << "at " << x << "," << y; }
                        if (inB) { ASSERT_NEAR(px[0], darkened, 1e-4 * darkened) << "at " << x << "," << y; }
                    }
                }
            EXPECT_GT(touched, 100) << op.name << " " << id;  // the spikes did spread
        }
    }
}

// ---- 4. Long rows --------------------------------------------------------------------------

TEST(HardCase, LongRowsWithHeavyOverlapStayFlatToTheRowEnd) {
    // 4096 px rows, every pixel a 200 px stain (~31,000 stains overlap each pixel). Fixed-point
    // sums cannot drift along a row: every fully covered pixel has the same bits, first to last.
    TempDir dir;
    const int W = 4096, H = 256;
    const std::string p = plate(dir, "long.exr", W, H, {"R", "G", "B"}, [](int, int, int) { return 0.5f; });
    struct Run {
        Op op;
        int tile;
        const char* id;
        int interiorX, interiorY;  // where every stain is complete
    };
    const Run runs[] = {
        {{"Defocus", "type: Defocus, size: 200"}, 4096, "out", 100, 100},  // one tile: whole 4096 px rows
        {{"Defocus", "type: Defocus, size: 200"}, 128, "out", 100, 100},
        {{"Defocus", "type: Defocus, size: 200"}, 4096, "plain", 100, 100},
        {{"MotionBlur", "type: MotionBlur, length: 200, angle: 0"}, 4096, "out", 100, 0},
    };
    for (const Run& run : runs) {
        const ImageBuffer out = render(filmScene(p, run.op), run.id, 0, run.tile);
        const std::string what = run.op.name + " " + run.id + " tile " + std::to_string(run.tile);
        const int x0 = run.interiorX, y0 = run.interiorY;
        const float* first = out.pixel(x0, y0);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c) {
                    const float v = out.pixel(x, y)[c];
                    ASSERT_NEAR(v, 0.5f, 0.5e-6f) << what << " at " << x << "," << y;
                    if (x >= x0 && x < W - x0 && y >= y0 && y < H - y0) {
                        ASSERT_TRUE(sameFloatBits(v, first[c])) << what << " drift at " << x << "," << y;
                    }
                }
        EXPECT_NEAR(out.pixel(W - 1, H / 2)[0], 0.5f, 0.5e-6f) << what << ": the right end of a row";
    }
}

// ---- 5. NaN and Inf ------------------------------------------------------------------------

struct Poison {
    int x, y, c;  // c = -1: every channel
    float value;
};
const Poison kPoison[] = {{20, 20, -1, kNaN}, {60, 20, 1, kNaN}, {20, 44, -1, kInf}, {60, 44, -1, -kInf}};

float poisoned(int x, int y, int c) {
    for (const Poison& p : kPoison)
        if (p.x == x && p.y == y && (p.c < 0 || p.c == c)) return p.value;
    return 0.25f;
}

// The documented replacement: NaN -> 0, +-Inf -> +-FLT_MAX.
float policy(int x, int y, int c) {
    const float v = poisoned(x, y, c);
    if (std::isnan(v)) return 0.f;
    if (std::isinf(v)) return std::copysign(FLT_MAX, v);
    return v;
}

TEST(HardCase, NanAndInfAreReplacedAndDoNotSpread) {
    TempDir dir;
    const int W = 96, H = 64;
    const std::string bad = plate(dir, "poisoned.exr", W, H, {"R", "G", "B"}, poisoned);
    const std::string replaced = plate(dir, "replaced.exr", W, H, {"R", "G", "B"}, policy);
    const std::string clean = plate(dir, "clean.exr", W, H, {"R", "G", "B"}, [](int, int, int) { return 0.25f; });
    const int reach = 5;
    for (const Op& op : scatterOps(9)) {
        // (Ordinary images: HardCase.NanInOrdinaryImagesIsReplacedInEveryTile.)
        for (const char* id : {"film", "op", "out"}) {
            const ImageBuffer b = render(filmScene(bad, op), id, 0, 32);
            const ImageBuffer r = render(filmScene(replaced, op), id, 0, 32);
            const ImageBuffer k = render(filmScene(clean, op), id, 0, 32);
            ASSERT_TRUE(allFinite(b)) << op.name << " " << id;
            // Exactly the documented replacement, everywhere.
            ASSERT_TRUE(sameBits(b, r)) << op.name << " " << id;
            // The poison stays within reach of its pixel: the rest of its row is clean.
            for (const Poison& p : kPoison)
                for (int x = 0; x < W; ++x)
                    if (std::abs(x - p.x) > reach && std::abs(x - (p.x == 20 ? 60 : 20)) > reach) {
                        ASSERT_TRUE(samePixelBits(b, k, x, p.y)) << op.name << " " << id << " spread to " << x << "," << p.y;
                    }
        }
        if (op.name == "Defocus") {
            // A NaN pixel has no weight: its neighbours fill it in.
            const ImageBuffer out = render(filmScene(bad, op), "out");
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(out.pixel(20, 20)[c], 0.25f, 1e-6f);
        }
    }
}

TEST(HardCase, NanInOrdinaryImagesIsReplacedInEveryTile) {
    // The scatter core replaces NaN by 0 in the tiles it computes; a tile it passes through
    // (every stain there a single pixel) must not hand the NaN on, or the output would depend on
    // the tiling. Depth 1 is sharp, depth 10 a 9 px stain, on the right only.
    TempDir dir;
    const std::string p = plate(dir, "nan.exr", 64, 64, {"R", "G", "B", "Z"}, [](int x, int y, int c) {
        if (c == 3) return x >= 48 ? 10.f : 1.f;
        if (x == 5 && y == 5) return kNaN;
        if (x == 40 && y == 40 && c == 2) return kInf;
        return 0.25f + 0.01f * float((x + y) % 7);
    });
    const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: '" + p + "'}\n"
                                  "  - {id: blur, type: Defocus, in: plate, curve: {points: [[1, 0], [10, 9]]}}\n"
                                  "  - {id: sharp, type: Defocus, in: plate, size: 1}\n"
                                  "  - {id: still, type: MotionBlur, in: plate, length: 0.5}\n"
                                  "  - {id: flare, type: Flare, in: plate, threshold: 0.5, length: 4}\n");
    const ImageBuffer big = render(s, "blur", 0, 64);
    for (int tile : {16, 32, 64}) {
        const ImageBuffer b = render(s, "blur", 0, tile);
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x)
                for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(b.pixel(x, y)[c])) << "tile " << tile << " at " << x << "," << y;
        EXPECT_TRUE(sameBits(b, big)) << "tile " << tile;
        EXPECT_EQ(b.pixel(5, 5)[0], 0.f) << "tile " << tile;
    }
    for (const char* id : {"sharp", "still", "flare"}) {
        const ImageBuffer b = render(s, id, 0, 16);
        EXPECT_EQ(b.pixel(5, 5)[0], 0.f) << id;
        if (std::string(id) != "flare") { EXPECT_EQ(b.pixel(40, 40)[2], FLT_MAX) << id; }
        EXPECT_TRUE(allFinite(b)) << id;
    }
}

TEST(HardCase, NonFiniteInputsAreCounted) {
    // Replacing NaN/Inf must not go unnoticed: the node that replaced them counts them, once per
    // value whatever the tiling (here 3 + 1 NaN and 3 + 3 infinite values); the CLI warns.
    TempDir dir;
    const std::string bad = plate(dir, "poisoned.exr", 96, 64, {"R", "G", "B"}, poisoned);
    const Scene s = filmScene(bad, scatterOps(9)[0]);
    for (int tile : {16, 64}) {
        for (const char* id : {"film", "plain"}) {
            Engine engine(s.graph, isolatedOptions(0, tile));
            engine.render(std::string(id) == "film" ? "out" : "plain");
            const auto& counts = engine.stats().nodes.at(id).counts;
            EXPECT_EQ(counts.count(nodes::kNanEvent) ? counts.at(nodes::kNanEvent) : 0, 4) << id << " tile " << tile;
            EXPECT_EQ(counts.count(nodes::kInfEvent) ? counts.at(nodes::kInfEvent) : 0, 6) << id << " tile " << tile;
            // Downstream of the replacement nothing is left to count.
            if (std::string(id) == "film") {
                EXPECT_TRUE(engine.stats().nodes.at("op").counts.empty());
            }
        }
    }
}

TEST(HardCase, NonFiniteMotionVectorsMeanNoMotion) {
    // A broken vector (NaN, Inf) means "no motion" for its pixel; it must not make the whole
    // frame scatter with the largest reach either.
    TempDir dir;
    const std::string p = plate(dir, "img.exr", 64, 64, {"R", "G", "B"}, [](int x, int y, int c) { return 0.1f * float((x + y + c) % 5); });
    const std::string v = plate(dir, "vec.exr", 64, 64, {"u", "v"}, [](int x, int y, int c) {
        if (x == 10 && y == 10) return c == 0 ? kInf : 0.f;
        if (x == 50 && y == 30) return c == 1 ? kNaN : 0.f;
        return 0.f;
    });
    const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: '" + p + "'}\n"
                                  "  - {id: vectors, type: Read, file: '" + v + "'}\n"
                                  "  - {id: blur, type: MotionBlur, in: plate, vectors: vectors}\n");
    Engine engine(s.graph);
    const ImageBuffer out = engine.render("blur");
    EXPECT_TRUE(sameBits(out, render(s, "plate")));
    const NodeStats& stats = engine.stats().nodes.at("blur");
    EXPECT_EQ(stats.skippedTiles, stats.tiles);
    std::string notes;
    for (const std::string& n : stats.notes) notes += n;
    EXPECT_THAT(notes, ::testing::HasSubstr("nothing moves"));
}

// ---- 6. Negative colour ------------------------------------------------------------------

TEST(HardCase, NegativeColourStaysNegativeWeightsNever) {
    // A grade pushes colours below 0: on the left (-0.2, 0.3, 0.6) with luminance 0.183 > 0, on
    // the right (-0.3, -0.2, -0.1), luminance < 0.
    TempDir dir;
    const std::string p = plate(dir, "colour.exr", 96, 64, {"R", "G", "B"}, [](int x, int, int c) {
        const float left[3] = {0.1f, 0.6f, 0.9f}, right[3] = {0.0f, 0.1f, 0.2f};
        return x < 48 ? left[c] : right[c];
    });
    const double graded[3] = {0.1f - 0.3, 0.6f - 0.3, 0.9f - 0.3};
    for (const Op& op : {Op{"Defocus", "type: Defocus, size: 15"}, Op{"MotionBlur", "type: MotionBlur, length: 15"},
                         Op{"Defocus energy", "type: Defocus, size: 15, stain: energy"}}) {
        const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: '" + p + "'}\n"
                                      "  - {id: graded, type: Grade, in: plate, offset: -0.3, black_clamp: false}\n"
                                      "  - {id: film, type: ToFilmSpace, in: graded}\n"
                                      "  - {id: op, in: film, " + op.params + "}\n"
                                      "  - {id: out, type: FromFilmSpace, in: op}\n"
                                      "  - {id: plain, in: graded, " + op.params + "}\n"
                                      "  - {id: oracle, in: graded, quality: reference, " + op.params + "}\n");
        for (const char* id : {"film", "op"}) {
            const ImageBuffer b = render(s, id);
            for (size_t i = 0; i < b.pixelCount(); ++i) ASSERT_GE(b.data()[i * 4 + 3], 0.f) << op.name << " " << id << ": film.L < 0";
        }
        const ImageBuffer out = render(s, "out");
        int negative = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 96; ++x) {
                const float* px = out.pixel(x, y);
                // Negative-luminance pixels neither add nor take light: each pixel is the left
                // colour (negative red kept) or, where only they arrived, black.
                if (px[0] == 0.f && px[1] == 0.f && px[2] == 0.f) {
                    ASSERT_GE(x, 48) << op.name << " at " << x << "," << y;
                    continue;
                }
                for (int c = 0; c < 3; ++c) ASSERT_NEAR(px[c], graded[c], 2e-6) << op.name << " at " << x << "," << y;
                ++negative;
            }
        EXPECT_GE(negative, 48 * 64) << op.name;
        // Ordinary images: plain averages, negative included, as the brute-force oracle says.
        const ImageBuffer plain = render(s, "plain"), oracle = render(s, "oracle");
        for (size_t i = 0; i < plain.pixelCount() * 3; ++i)
            ASSERT_NEAR(plain.data()[i], oracle.data()[i], 1e-6f) << op.name << " plain value " << i;
    }
}

// ---- 7. Extreme curves ---------------------------------------------------------------------

// A 1-row plate of test colours: grey values from 1e-30 to FLT_MAX, and colours with a
// negative red but positive luminance.
std::vector<std::array<float, 3>> curveTestColours() {
    std::vector<std::array<float, 3>> out;
    for (float v : {1e-30f, 1e-20f, 1e-10f, 1e-6f, 1e-3f, 0.01f, 0.18f, 0.25f, 0.3f, 0.37f, 0.45f, 0.5f, 0.75f, 1.f, 2.f,
                    10.f, 1000.f, 65504.f, 1e6f, 1e9f, 1e15f, 1e20f, 1e30f, FLT_MAX}) {
        out.push_back({v, v, v});
        out.push_back({-0.2f * v, v, 0.5f * v});
    }
    return out;
}

// Round trip ToFilmSpace -> FromFilmSpace of the test colours under `curve` (YAML).
ImageBuffer roundTrip(const TempDir& dir, const std::string& curve, const std::vector<std::array<float, 3>>& colours) {
    const std::string p = plate(dir, "colours.exr", int(colours.size()), 1, {"R", "G", "B"},
                                [&](int x, int, int c) { return colours[size_t(x)][size_t(c)]; });
    const Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: '" + p + "'}\n"
                                  "  - {id: film, type: ToFilmSpace, in: plate, curve: " + curve + "}\n"
                                  "  - {id: out, type: FromFilmSpace, in: film}\n");
    return render(s, "out");
}

// The documented round-trip tolerance of one channel: the film values carry float rounding
// (relative 2^-24 each, 2^-23 for their ratio), which F^-1 scales by |F(c) / (c F'(c))|, then
// the result is rounded to float once more. Defined while every film value of the pixel is a
// normal float no larger than 1e30.
double roundTripTolerance(const kernels::FilmCurve& f, double c) {
    const double h = std::max(1e-9, std::fabs(c) * 1e-6);
    const double slope = (f.apply(c + h) - f.apply(c - h)) / (2 * h);
    return std::ldexp(std::fabs(f.apply(c)) / slope, -22) + std::ldexp(std::fabs(c), -23) +
           1e-12 * std::max(1.0, std::fabs(f.apply(c))) / slope;  // + F^-1's Newton tolerance
}

void checkRoundTrip(const std::string& curveYaml, const kernels::FilmCurve& f, const TempDir& dir) {
    const auto colours = curveTestColours();
    const ImageBuffer out = roundTrip(dir, curveYaml, colours);
    ASSERT_TRUE(allFinite(out)) << curveYaml;
    for (size_t i = 0; i < colours.size(); ++i) {
        const auto& in = colours[i];
        const float* px = out.pixel(int(i), 0);
        const double L = 0.3 * in[0] + 0.59 * in[1] + 0.11 * in[2];
        double peak = L, smallest = INFINITY;
        for (int c = 0; c < 3; ++c) {
            const double film = L * f.apply(in[size_t(c)]);
            peak = std::max(peak, std::fabs(film));
            if (in[size_t(c)] != 0) smallest = std::min(smallest, std::fabs(film));
        }
        const std::string what = curveYaml + " colour (" + std::to_string(in[0]) + ", " + std::to_string(in[1]) + ", " +
                                 std::to_string(in[2]) + ")";
        if (peak > 1e30) {
            // Too bright for film space: darkened, hue kept, to a largest film value of 1e30.
            const double s = double(px[1]) / in[1];
            EXPECT_LT(s, 1.0) << what;
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(px[c], in[size_t(c)] * s, 1e-5 * std::fabs(in[size_t(c)] * s)) << what;
            const double Lout = 0.3 * px[0] + 0.59 * px[1] + 0.11 * px[2];
            double peakOut = Lout;
            for (int c = 0; c < 3; ++c) peakOut = std::max(peakOut, std::fabs(Lout * f.apply(px[c])));
            EXPECT_NEAR(peakOut, 1e30, 1e-4 * 1e30) << what;
        } else if (L >= FLT_MIN && smallest >= FLT_MIN) {
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(px[c], in[size_t(c)], roundTripTolerance(f, in[size_t(c)])) << what << " channel " << c;
        } else {
            // Film values below the normal floats: finite and no larger than the input, but
            // precision degrades towards 0.
            for (int c = 0; c < 3; ++c) EXPECT_LE(std::fabs(px[c]), 2 * std::fabs(in[size_t(c)])) << what << " channel " << c;
        }
    }
}

TEST(HardCase, ExtremeGammaRoundTrip) {
    TempDir dir;
    for (double g : {0.1, 0.45, 1.0, 2.2, 10.0}) {
        std::ostringstream yaml;
        yaml << "{gamma: " << g << "}";
        checkRoundTrip(yaml.str(), kernels::FilmCurve::gamma(g), dir);
    }
}

TEST(HardCase, NearlyFlatLutSegmentRoundTrip) {
    // F^-1 is ill-conditioned where F is nearly flat (slope 1.2e-3, then 1.2e-6 on [0.25, 0.5]):
    // the round trip still holds to the condition-scaled tolerance, and stays on the segment.
    TempDir dir;
    for (const char* flatY : {"0.3003", "0.3000003"}) {
        const std::string yaml = std::string("{points: [[0, 0], [0.25, 0.3], [0.5, ") + flatY + "], [1, 1]]}";
        const kernels::FilmCurve f = kernels::FilmCurve::points({{0, 0}, {0.25, 0.3}, {0.5, std::stod(flatY)}, {1, 1}});
        checkRoundTrip(yaml, f, dir);
        const auto colours = curveTestColours();
        const ImageBuffer out = roundTrip(dir, yaml, colours);
        for (size_t i = 0; i < colours.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const float in = colours[i][size_t(c)];
                if (in > 0.25f && in < 0.5f) {
                    EXPECT_GE(out.pixel(int(i), 0)[c], 0.25f - 1e-6f) << yaml << " " << in;
                    EXPECT_LE(out.pixel(int(i), 0)[c], 0.5f + 1e-6f) << yaml << " " << in;
                }
            }
    }
}

}  // namespace
