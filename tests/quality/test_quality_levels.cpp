// Defocus quality levels against exact: each approximate level stays above its documented PSNR
// floor (docs/accuracy_vs_time.md) on small test frames, so an accuracy regression fails here;
// reference equals exact to float rounding; multires and preview do not depend on tiling or
// threads (their coarse grid is global). Speed is never asserted.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

using namespace filmcomp;
using filmcomp::testing::renderNode;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

namespace {

constexpr int kWidth = 256, kHeight = 160;

// PSNR floors against exact, in dB, on tonemapped RGB x / (1 + x): about 2 dB under the lowest
// value the frames below measure (the test prints them). Documented in docs/accuracy_vs_time.md.
// The frames are dense with hard-edged bokeh, where PSNR is harsh: on them a 1 px shift of the
// exact result, or stains 5% too large, already measure 20 to 24 dB.
const std::map<std::string, double> kPsnrFloor = {{"fast", 56.5}, {"multires", 16.5}, {"preview", 10.5}, {"levels16", 18.0}};

// Defocus parameters of each level.
const std::map<std::string, std::string> kLevel = {{"exact", ""},
                                                   {"reference", ", quality: reference"},
                                                   {"fast", ", quality: fast"},
                                                   {"multires", ", quality: multires"},
                                                   {"preview", ", quality: preview"},
                                                   {"levels16", ", levels: 16"}};

// Test frames like scripts/accuracy_vs_time.py's, small: a dark textured background, mid-tone
// boxes (`shapes`), small HDR lights of several colours, and Z ramping from 1 (left) to 10 (right).
std::string testFrame(const TempDir& dir, const std::string& name, bool shapes, unsigned seed) {
    struct Light {
        int x, y, size;
        float rgb[3];
    };
    struct Box {
        int x0, y0, x1, y1;
        float rgb[3];
    };
    // mt19937's numbers are the same everywhere; the distributions of <random> are not, so the
    // mapping to [a, b) is done here.
    std::mt19937 rng(seed);
    auto uniform = [&](float a, float b) { return a + (b - a) * float(double(rng()) / 4294967296.0); };
    const float palette[6][3] = {{1.f, .55f, .15f}, {1.f, 1.f, .95f}, {1.f, .12f, .08f},
                                 {.2f, .4f, 1.f},   {.2f, 1.f, .35f}, {1.f, .2f, .85f}};
    std::vector<Light> lights;
    for (int i = 0; i < 60; ++i) {
        Light l{int(rng() % kWidth), int(rng() % kHeight), 1 + int(rng() % 3) / 2, {}};
        const float v = uniform(4.f, 60.f);
        const float* c = palette[rng() % 6];
        for (int k = 0; k < 3; ++k) l.rgb[k] = v * c[k];
        lights.push_back(l);
    }
    std::vector<Box> boxes;
    for (int i = 0; shapes && i < 8; ++i) {
        const int x = int(rng() % kWidth), y = int(rng() % kHeight), w = 8 + int(rng() % 30), h = 8 + int(rng() % 20);
        const float v = uniform(.1f, .5f);
        boxes.push_back({x, y, x + w, y + h, {v * uniform(.6f, 1.f), v * uniform(.6f, 1.f), v * uniform(.6f, 1.f)}});
    }
    const std::string path = dir.file(name + ".exr");
    writeExr(path, kWidth, kHeight, {"R", "G", "B", "Z"}, [&](int x, int y, int c) {
        if (c == 3) return 1.f + 9.f * float(x) / float(kWidth - 1) + 0.3f * std::sin(float(y) * 0.12f);
        for (auto it = lights.rbegin(); it != lights.rend(); ++it)
            if (x >= it->x && x < it->x + it->size && y >= it->y && y < it->y + it->size) return it->rgb[c];
        for (auto it = boxes.rbegin(); it != boxes.rend(); ++it)
            if (x >= it->x0 && x < it->x1 && y >= it->y0 && y < it->y1) return it->rgb[c];
        const float tex = 0.5f + 0.5f * std::sin(float(x) * 0.21f + float(y % 13) * 0.4f) * std::cos(float(y) * 0.17f);
        return (0.005f + 0.06f * tex + 0.015f * float((x * 7 + y * 3) % 5) / 4.f) * (c == 2 ? 1.25f : c == 0 ? .9f : 1.f);
    });
    return path;
}

// ToFilmSpace -> Defocus (sharp at depth 4, `diameter` px at both edges) -> FromFilmSpace.
Scene defocusScene(const std::string& plate, int diameter, const std::string& level) {
    const std::string d = std::to_string(diameter);
    return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                         "  - {id: film, type: ToFilmSpace, in: plate, curve: {gamma: 2.2}}\n"
                         "  - {id: blur, type: Defocus, in: film, curve: {points: [[1.3, " + d + "], [4, 0], [9.7, " + d +
                         "]]}, aperture: {blades: 6, rotation: 15, roundness: 0.2}" + kLevel.at(level) + "}\n"
                         "  - {id: out, type: FromFilmSpace, in: blur}\n");
}

// PSNR of RGB (channels 0-2) tonemapped by x / (1 + x), peak 1; infinity when identical.
double psnr(const ImageBuffer& a, const ImageBuffer& b) {
    EXPECT_EQ(a.box(), b.box());
    EXPECT_EQ(a.channels(), b.channels());
    auto tone = [](float v) { return v > 0 ? double(v) / (1.0 + double(v)) : 0.0; };
    double sum = 0;
    for (size_t i = 0; i < a.pixelCount(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double e = tone(a.data()[i * size_t(a.channels()) + size_t(c)]) - tone(b.data()[i * size_t(b.channels()) + size_t(c)]);
            sum += e * e;
        }
    const double mse = sum / double(a.pixelCount() * 3);
    return mse == 0 ? INFINITY : 10 * std::log10(1 / mse);
}

struct Frame {
    std::string name;
    bool shapes;
    unsigned seed;
};
const Frame kFrames[] = {{"lights", false, 11}, {"lights_and_shapes", true, 23}};
const int kDiameters[] = {24, 48};

TEST(QualityLevels, EveryApproximateLevelStaysAboveItsPsnrFloor) {
    TempDir dir;
    for (const Frame& f : kFrames) {
        const std::string plate = testFrame(dir, f.name, f.shapes, f.seed);
        for (int diameter : kDiameters) {
            const ImageBuffer exact = renderNode(defocusScene(plate, diameter, "exact"), "out");
            for (const auto& [level, floor] : kPsnrFloor) {
                const double p = psnr(renderNode(defocusScene(plate, diameter, level), "out"), exact);
                std::printf("  %-18s %2d px  %-9s %6.2f dB (floor %g)\n", f.name.c_str(), diameter, level.c_str(), p, floor);
                EXPECT_GE(p, floor) << level << " on " << f.name << " at " << diameter << " px";
            }
        }
    }
}

// PSNR hardly sees a brightness error (10% brighter everywhere is ~43 dB), so the light itself is
// checked: a flat image stays flat, and energy stains conserve the sum, at every level.
TEST(QualityLevels, EveryLevelKeepsAFlatImageFlat) {
    TempDir dir;
    const std::string plate = dir.file("flat.exr");
    writeExr(plate, 150, 90, {"R", "G", "B", "Z"}, [](int x, int, int c) { return c == 3 ? 1.f + 9.f * float(x) / 149.f : 0.2f + 0.15f * float(c); });
    for (const char* level : {"fast", "multires", "preview", "levels16"}) {
        const ImageBuffer out = renderNode(defocusScene(plate, 110, level), "out", 0, 32);
        for (int y = 0; y < 90; ++y)
            for (int x = 0; x < 150; ++x)
                for (int c = 0; c < 3; ++c)
                    ASSERT_NEAR(out.pixel(x, y)[c], 0.2f + 0.15f * float(c), 2e-6f) << level << " at " << x << "," << y;
    }
}

TEST(QualityLevels, EnergyStainsConserveLightAtEveryLevel) {
    TempDir dir;
    const std::string plate = dir.file("lights.exr");
    // Lights only well inside, so that no stain (up to 100 px, plus a coarse cell) is clipped.
    writeExr(plate, 300, 240, {"R", "G", "B"}, [](int x, int y, int c) {
        const bool inside = x >= 60 && x < 240 && y >= 60 && y < 180;
        return inside && (x * 7 + y * 13) % 53 == 0 ? 5.f + float((x + 2 * y + c) % 9) : 0.f;
    });
    // One constant size per render (no depth, so no occlusion layers either): 12 and 40 px take
    // preview to its 1/2 and 1/4 grids, 40 and 100 px multires.
    for (const char* level : {"exact", "fast", "multires", "preview", "levels16"})
        for (int size : {12, 40, 100}) {
            Scene s = sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                                    "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                    "  - {id: blur, type: Defocus, in: film, stain: energy, size: " + std::to_string(size) +
                                    kLevel.at(level) + "}\n");
            const ImageBuffer before = renderNode(s, "film");
            const ImageBuffer after = renderNode(s, "blur");
            for (int c = 0; c < 4; ++c) {
                double a = 0, b = 0;
                for (size_t i = 0; i < before.pixelCount(); ++i) {
                    a += before.data()[i * size_t(before.channels()) + size_t(c)];
                    b += after.data()[i * size_t(after.channels()) + size_t(c)];
                }
                // fast's crossings are within a pixel of the stain's, so its light is within
                // about a pixel row per stain of the sum (measured 0.8% at 12 px, 0.2% at 40 px).
                const double tolerance = std::string(level) == "fast" ? 0.15 / size : 1e-5;
                EXPECT_NEAR(b, a, tolerance * a) << level << " at " << size << " px, channel " << c;
            }
        }
}

// PSNR barely notices misplaced coarse stains (a half-cell shift of the upsampling costs < 1 dB
// above), so the bokeh of single lights are measured: their centroid and shape against exact's.
TEST(QualityLevels, CoarseBokehStayCentredOnTheirLights) {
    TempDir dir;
    // 16 lights on black, 128 px apart, at every position modulo 4 (x and y) on the coarse grids.
    constexpr int kSpacing = 128, kN = 4, kSize = kN * kSpacing + 64, kHalf = 60;
    std::vector<std::pair<int, int>> lights;
    for (int j = 0; j < kN; ++j)
        for (int i = 0; i < kN; ++i) lights.emplace_back(64 + kSpacing * i + i, 64 + kSpacing * j + j);
    const std::string plate = dir.file("lights.exr");
    writeExr(plate, kSize, kSize, {"R", "G", "B", "Z"}, [&](int x, int y, int c) {
        if (c == 3) return 5.f;
        for (const auto& [lx, ly] : lights)
            if (x == lx && y == ly) return 20.f;
        return 0.f;
    });
    struct Bokeh {
        double cx = 0, cy = 0;
        std::vector<bool> mask;
        int area = 0;
    };
    // The bokeh of each light: the pixels brighter than 1 in a window around it.
    auto bokeh = [&](const ImageBuffer& img) {
        std::vector<Bokeh> out;
        for (const auto& [lx, ly] : lights) {
            Bokeh b;
            for (int y = -kHalf; y <= kHalf; ++y)
                for (int x = -kHalf; x <= kHalf; ++x) {
                    const bool lit = img.pixel(lx + x, ly + y)[0] > 1.f;
                    b.mask.push_back(lit);
                    if (lit) b.cx += x, b.cy += y, ++b.area;
                }
            b.cx /= std::max(b.area, 1);
            b.cy /= std::max(b.area, 1);
            out.push_back(std::move(b));
        }
        return out;
    };
    struct Case {
        const char* level;
        int diameter, shift;  // the coarse grid (1/2^shift) that level uses for that diameter
        double minIou;
    };
    // IoU floors a few hundredths under the measured 0.87 (multires, 1/2), 0.89 (1/4) and 0.76 (preview at 40 px).
    for (const Case& k : {Case{"multires", 40, 1, 0.84}, Case{"multires", 100, 2, 0.86}, Case{"preview", 40, 2, 0.72},
                          Case{"preview", 100, 2, 0.86}}) {
        const std::string d = std::to_string(k.diameter);
        // Binary stains: over black, film space makes any coverage of a light its full colour, so
        // the thresholded bokeh of anti-aliased stains would be their whole rim, not their shape.
        auto scene = [&](const std::string& level) {
            return sceneFromText("filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: " + plate + "}\n"
                                 "  - {id: film, type: ToFilmSpace, in: plate}\n"
                                 "  - {id: blur, type: Defocus, in: film, antialias: false, curve: {points: [[0, " + d + "]]}" + kLevel.at(level) + "}\n"
                                 "  - {id: out, type: FromFilmSpace, in: blur}\n");
        };
        const std::vector<Bokeh> exact = bokeh(renderNode(scene("exact"), "out", 0, 64));
        const std::vector<Bokeh> coarse = bokeh(renderNode(scene(k.level), "out", 0, 64));
        const std::string what = std::string(k.level) + " at " + d + " px";
        // A source lands in its coarse cell, whose centre is up to (2^shift - 1) / 2 px away; over
        // the 4 x 4 positions the offsets cancel.
        const double maxOffset = ((1 << k.shift) - 1) / 2.0 + 0.05;
        double meanDx = 0, meanDy = 0;
        for (size_t i = 0; i < lights.size(); ++i) {
            const double dx = coarse[i].cx - exact[i].cx, dy = coarse[i].cy - exact[i].cy;
            EXPECT_LE(std::fabs(dx), maxOffset) << what << ", light " << i;
            EXPECT_LE(std::fabs(dy), maxOffset) << what << ", light " << i;
            meanDx += dx / double(lights.size());
            meanDy += dy / double(lights.size());
            int both = 0, either = 0;
            for (size_t p = 0; p < exact[i].mask.size(); ++p) {
                both += exact[i].mask[p] && coarse[i].mask[p];
                either += exact[i].mask[p] || coarse[i].mask[p];
            }
            EXPECT_GE(double(both) / either, k.minIou) << what << ", light " << i;
            // Coarse bokeh grow (film space lets any bilinear coverage of the light win), never shrink.
            EXPECT_GE(coarse[i].area, exact[i].area) << what << ", light " << i;
            EXPECT_LE(coarse[i].area, exact[i].area * 1.4) << what << ", light " << i;
        }
        EXPECT_NEAR(meanDx, 0, 0.05) << what;
        EXPECT_NEAR(meanDy, 0, 0.05) << what;
    }
}

TEST(QualityLevels, CoarseLevelsReallyApproximateLargeStains) {
    // The floors above would also pass if multires/preview silently fell back to exact; they do not:
    // at 48 px both scatter coarse stains and differ from exact.
    TempDir dir;
    const std::string plate = testFrame(dir, "lights", false, 11);
    const ImageBuffer exact = renderNode(defocusScene(plate, 48, "exact"), "out");
    for (const char* level : {"fast", "multires", "preview"})
        EXPECT_LT(psnr(renderNode(defocusScene(plate, 48, level), "out"), exact), 80.0) << level;
}

TEST(QualityLevels, MultiresIsExactBelowItsCoarseThreshold) {
    // multires scatters at reduced resolution only from 32 px on: with every stain smaller, it is exact.
    TempDir dir;
    const std::string plate = testFrame(dir, "lights_and_shapes", true, 23);
    for (int diameter : {16, 31})
        EXPECT_TRUE(sameBits(renderNode(defocusScene(plate, diameter, "multires"), "out"),
                             renderNode(defocusScene(plate, diameter, "exact"), "out")))
            << diameter;
}

TEST(QualityLevels, ReferenceAndExactAgreeToFloatRounding) {
    TempDir dir;
    for (const Frame& f : kFrames) {
        const std::string plate = testFrame(dir, f.name, f.shapes, f.seed);
        for (int diameter : kDiameters) {
            // Compared in film space (the Defocus output itself) and after FromFilmSpace.
            for (const char* node : {"blur", "out"}) {
                const ImageBuffer exact = renderNode(defocusScene(plate, diameter, "exact"), node);
                const ImageBuffer reference = renderNode(defocusScene(plate, diameter, "reference"), node);
                ASSERT_EQ(exact.box(), reference.box());
                ASSERT_EQ(exact.channels(), reference.channels());
                for (size_t i = 0; i < exact.pixelCount() * size_t(exact.channels()); ++i)
                    ASSERT_NEAR(exact.data()[i], reference.data()[i], 2e-6f * std::fabs(reference.data()[i]) + 1e-30f)
                        << f.name << " " << diameter << " px, " << node << ", value " << i;
            }
        }
    }
}

TEST(QualityLevels, CoarseLevelsChangeNoBitWithTileSizeOrThreads) {
    TempDir dir;
    const std::string plate = testFrame(dir, "lights_and_shapes", true, 23);
    // 100 px reaches the 1/4 grid of multires too (>= 96 px); preview goes there from 24 px.
    for (int diameter : {48, 100})
        for (const char* level : {"fast", "multires", "preview"}) {
            const Scene s = defocusScene(plate, diameter, level);
            const ImageBuffer base = renderNode(s, "out", 1, 64);
            for (int threads : {1, 2, 4})
                for (int tile : {16, 64, 128, 40})
                    EXPECT_TRUE(sameBits(base, renderNode(s, "out", threads, tile)))
                        << level << " " << diameter << " px, " << threads << " threads, tile " << tile;
        }
}

TEST(QualityLevels, CoarseGridIsGlobalUnderTranslationByItsCell) {
    // The same content at an offset that is a multiple of the coarsest cell (4 px) gives the same
    // bits: sources land in the same coarse cells relative to the content, whatever the tiles.
    TempDir dir;
    const std::string a = dir.file("a.exr"), b = dir.file("b.exr");
    constexpr int kMargin = 64, kW = 96, kH = 64, kDx = 36, kDy = 20;
    auto content = [](int x, int y, int c) {
        if (c == 3) return 1.f + 9.f * float(x) / float(kW);
        return (x * 5 + y * 3) % 37 == 0 ? 12.f + 3.f * float(c) : 0.02f + 0.01f * float((x + y + c) % 3);
    };
    auto frame = [&](int ox, int oy) {
        return [=](int x, int y, int c) {
            const int u = x - ox, v = y - oy;
            return u >= 0 && u < kW && v >= 0 && v < kH ? content(u, v, c) : (c == 3 ? 4.f : 0.f);
        };
    };
    writeExr(a, kW + 2 * kMargin, kH + 2 * kMargin, {"R", "G", "B", "Z"}, frame(kMargin, kMargin));
    writeExr(b, kW + 2 * kMargin + kDx, kH + 2 * kMargin + kDy, {"R", "G", "B", "Z"}, frame(kMargin + kDx, kMargin + kDy));
    for (const char* level : {"multires", "preview"}) {
        const ImageBuffer outA = renderNode(defocusScene(a, 40, level), "blur", 0, 32);
        const ImageBuffer outB = renderNode(defocusScene(b, 40, level), "blur", 0, 48);
        for (int y = 0; y < kH + 2 * kMargin; ++y)
            for (int x = 0; x < kW + 2 * kMargin; ++x)
                for (int c = 0; c < outA.channels(); ++c)
                    ASSERT_EQ(outA.pixel(x, y)[c], outB.pixel(x + kDx, y + kDy)[c]) << level << " at " << x << "," << y << " c" << c;
    }
}

}  // namespace
