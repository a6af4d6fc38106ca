#include "kernel_test_support.h"

#include "nodes/kernels/lens_shape.h"
#include "nodes/kernels/stain_outline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace filmcomp::kernels {
namespace {

using kernel_test::kPi;
using kernel_test::randomImage;
using kernel_test::starPath;
using kernel_test::TestImage;

// The circle a flatness of 1/256 makes (0.25 px off at 128 px).
constexpr double kFlatness = 1.0 / 256;

struct Shape {
    const char* name;
    ApertureShape exact;
    ApertureOutline outline;
};

ApertureMask ringCells(int size, double inner, double outer) {
    ApertureMask mask{size, size, std::vector<uint8_t>(size_t(size) * size_t(size))};
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const double r = std::hypot(-1 + (i + 0.5) * 2 / size, 1 - (j + 0.5) * 2 / size);
            mask.inside[size_t(j) * size_t(size) + size_t(i)] = r >= inner && r <= outer;
        }
    return mask;
}

std::vector<Shape> shapes() {
    std::vector<Shape> out;
    const auto bezier = [&](const char* name, const BezierPath& path) {
        out.push_back({name, ApertureShape::fromBezier(path), ApertureOutline::fromBezier(path, kFlatness, 64)});
    };
    bezier("hexagon", polygonAperture(6, 0, 0));
    bezier("pentagon turned 17 deg", polygonAperture(5, 17, 0));
    bezier("rounded blades", polygonAperture(7, 5, 0.6));
    bezier("circle", polygonAperture(0, 0, 0));
    bezier("star", starPath());
    LensShape ring;
    ring.innerRadius = 0.5;
    ring.aspect = 0.7;
    bezier("oval ring (inner_radius, aspect)", withLensShape(polygonAperture(0, 0, 0), ring));
    const ApertureMask cells = ringCells(33, 0.35, 0.95);
    out.push_back({"ring mask", ApertureShape::fromMask(cells.width, cells.height, cells.inside),
                   ApertureOutline::fromMask(cells)});
    return out;
}

// One source of value 1 through the outline, and through the rasterised stain, at (x, y) of
// `box` (which the stain stays within, whatever the position).
std::vector<float> splatOne(const Box2i& box, const Stain* stain, const StainOutline* outline, int x = 0, int y = 0) {
    ExactAccumulator acc({box.x0 + x, box.y0 + y, box.x1 + x, box.y1 + y}, 1);
    const float one = 1;
    if (stain) acc.splat(x, y, *stain, &one);
    else acc.splatOutline(x, y, *outline, &one);
    std::vector<float> out(size_t(box.area()));
    acc.resolve(out.data(), 1, size_t(box.width()));
    return out;
}

TEST(StainOutline, CoversTheRasterisedStainButForSomeEdgePixels) {
    for (const Shape& shape : shapes())
        for (double diameter : {24.0, 64.3, 128.0})
            for (bool flipped : {false, true}) {
                SCOPED_TRACE(std::string(shape.name) + " at " + std::to_string(diameter) + (flipped ? " flipped" : ""));
                const int r = int(diameter) / 2 + 3;
                const Box2i box{-r, -r, r + 1, r + 1};
                Stain stain = rasterizeStain(shape.exact, diameter);
                if (flipped) {
                    std::vector<Span> spans;
                    for (const Span& s : stain.spans) spans.push_back({-s.dy, 1 - s.x1, 1 - s.x0, s.weight});
                    stain = stainFromSpans(std::move(spans));
                }
                const StainOutline outline = shape.outline.at(diameter, flipped);
                const std::vector<float> exact = splatOne(box, &stain, nullptr);
                // The rounding depends on where the source is (the sheared buffer's rows are global).
                for (auto [x, y] : {std::pair{0, 0}, {3, -7}, {-1000, 2161}, {4095, 1}}) {
                    const std::vector<float> fast = splatOne(box, nullptr, &outline, x, y);
                    int64_t both = 0, either = 0;
                    for (size_t i = 0; i < exact.size(); ++i) {
                        // Binary: each pixel is 0 or 1 in both (a crossing off by a pixel never
                        // doubles a pixel up or leaves a negative one).
                        ASSERT_TRUE(fast[i] == 0 || fast[i] == 1) << fast[i] << " at " << x << ", " << y;
                        both += exact[i] == 1 && fast[i] == 1;
                        either += exact[i] == 1 || fast[i] == 1;
                    }
                    // At 24 px a pixel off on a row's end is 1/24 of it; at 128 px, 1/128.
                    EXPECT_GE(double(both) / double(either), diameter < 30 ? 0.85 : diameter < 100 ? 0.93 : 0.96);
                }
            }
}

TEST(StainOutline, ParallelEdgesShareADirection) {
    // A hexagon with a corner along +x has flat top and bottom: its four other sides are two
    // pairs of parallel edges, so two sheared buffers serve every diameter.
    EXPECT_EQ(ApertureOutline::fromBezier(polygonAperture(6, 0, 0), kFlatness, 64).slopes().size(), 2u);
    // A circle needs many directions; asked for at most 4, it is its 8 chords.
    EXPECT_GT(ApertureOutline::fromBezier(polygonAperture(0, 0, 0), kFlatness, 64).slopes().size(), 8u);
    EXPECT_EQ(ApertureOutline::fromBezier(polygonAperture(0, 0, 0), kFlatness, 4).slopes().size(), 4u);
    // A mask's edges are all vertical.
    EXPECT_EQ(ApertureOutline::fromMask(ringCells(17, 0.3, 0.9)).slopes().size(), 1u);
    // A noisy mask has thousands of edges: past the budget the outline comes back empty (its spans
    // are cheaper) before its rows are examined one by one.
    ApertureMask noise{512, 512, std::vector<uint8_t>(512 * 512)};
    std::mt19937 rng(3);
    for (uint8_t& cell : noise.inside) cell = rng() % 2;
    const ApertureOutline noisy = ApertureOutline::fromMask(noise);
    EXPECT_TRUE(noisy.at(2048, false, 1000).edges.empty());
    EXPECT_FALSE(noisy.at(2048, false).edges.empty());
    // A stain's cost does not grow with its size.
    const ApertureOutline hexagon = ApertureOutline::fromBezier(polygonAperture(6, 0, 0), kFlatness, 64);
    EXPECT_EQ(hexagon.at(32, false).updates(), hexagon.at(1024, false).updates());
}

// Sources scattered into one box, or into tiles of it in another order: the same bits.
TEST(StainOutline, SameBitsForAnyTilingAndOrder) {
    const Box2i frame{-7, 3, 89, 83};
    const TestImage image = randomImage(frame, 3, 11);
    const ApertureOutline hexagon = ApertureOutline::fromBezier(polygonAperture(6, 10, 0), kFlatness, 64);
    const ApertureOutline circle = ApertureOutline::fromBezier(polygonAperture(0, 0, 0), kFlatness, 64);
    std::vector<StainOutline> stains;
    for (double d : {9.0, 17.5, 31.0, 60.0})
        for (bool flipped : {false, true}) {
            stains.push_back(hexagon.at(d, flipped));
            stains.push_back(circle.at(d * 0.8, flipped));
        }
    // Each source's stain, by a fixed hash of its position; the two apertures have their own
    // slopes, so each box takes the hexagon's or the circle's.
    const auto stainOf = [&](int x, int y, int aperture) -> const StainOutline& {
        const size_t k = size_t(std::abs(x * 7 + y * 13)) % (stains.size() / 2);
        return stains[k * 2 + size_t(aperture)];
    };
    for (int aperture : {0, 1}) {
        const auto scatter = [&](const Box2i& box, bool reversed) {
            ExactAccumulator acc(box, 3);
            std::vector<std::pair<int, int>> order;
            for (int y = frame.y0; y < frame.y1; ++y)
                for (int x = frame.x0; x < frame.x1; ++x) order.push_back({x, y});
            if (reversed) std::reverse(order.begin(), order.end());
            for (auto [x, y] : order) acc.splatOutline(x, y, stainOf(x, y, aperture), image.pixel(x, y));
            std::vector<float> out(size_t(box.area()) * 3);
            acc.resolve(out.data(), 3, size_t(box.width()) * 3);
            return out;
        };
        const std::vector<float> whole = scatter(frame, false);
        for (int edge : {16, 23, 40})
            for (int ty = frame.y0; ty < frame.y1; ty += edge)
                for (int tx = frame.x0; tx < frame.x1; tx += edge) {
                    const Box2i tile = intersect(Box2i{tx, ty, tx + edge, ty + edge}, frame);
                    const std::vector<float> part = scatter(tile, (tx + ty) % 2 != 0);
                    for (int y = tile.y0; y < tile.y1; ++y)
                        for (int x = tile.x0; x < tile.x1; ++x)
                            for (int c = 0; c < 3; ++c)
                                ASSERT_EQ(part[(size_t(y - tile.y0) * size_t(tile.width()) + size_t(x - tile.x0)) * 3 + size_t(c)],
                                          whole[(size_t(y - frame.y0) * size_t(frame.width()) + size_t(x - frame.x0)) * 3 + size_t(c)])
                                    << "aperture " << aperture << " tile " << edge << " at " << x << ", " << y;
                }
    }
}

// An accumulator is reused from tile to tile (one per thread), its buffers cleared as resolve()
// reads them: each tile must come out as from a new one, after a tile that was abandoned
// before its resolve() (an exception) too, and across boxes of other sizes.
TEST(StainOutline, AReusedAccumulatorGivesWhatANewOneGives) {
    const Box2i frame{-20, -9, 70, 61};
    const TestImage image = randomImage(frame, 3, 5);
    const ApertureOutline shape = ApertureOutline::fromBezier(polygonAperture(6, 15, 0.2), kFlatness, 4);
    const StainOutline outline = shape.at(37, false);
    const Stain stain = rasterizeStain(ApertureShape::fromBezier(polygonAperture(6, 15, 0.2)), 11);
    const auto scatter = [&](ExactAccumulator& acc) {
        for (int y = frame.y0; y < frame.y1; ++y)
            for (int x = frame.x0; x < frame.x1; ++x) {
                if ((x + y) % 3 == 0) acc.splat(x, y, stain, image.pixel(x, y));
                else acc.splatOutline(x, y, outline, image.pixel(x, y));
            }
    };
    const auto resolved = [](ExactAccumulator& acc) {
        std::vector<float> out(size_t(acc.box().area()) * 3);
        acc.resolve(out.data(), 3, size_t(acc.box().width()) * 3);
        return out;
    };
    ExactAccumulator reused(frame, 3);
    scatter(reused);  // abandoned: no resolve
    for (const Box2i& tile : {Box2i{0, 0, 32, 32}, Box2i{-20, -9, 12, 23}, Box2i{0, 0, 32, 32}, Box2i{40, 30, 70, 61},
                              Box2i{-20, -9, 70, 61}, Box2i{5, 7, 13, 9}}) {
        reused.reset(tile);
        scatter(reused);
        ExactAccumulator fresh(tile, 3);
        scatter(fresh);
        EXPECT_EQ(resolved(reused), resolved(fresh)) << tile.x0 << ", " << tile.y0;
    }
    reused.reset({0, 0, 32, 32});
    scatter(reused);
    reused.reset({-3, -3, 40, 40});  // the last tile abandoned too
    scatter(reused);
    ExactAccumulator fresh({-3, -3, 40, 40}, 3);
    scatter(fresh);
    EXPECT_EQ(resolved(reused), resolved(fresh));
}

TEST(StainOutline, AHugeValueLeavesNothingOutsideItsStain) {
    const ApertureOutline hexagon = ApertureOutline::fromBezier(polygonAperture(6, 0, 0), kFlatness, 64);
    const StainOutline stain = hexagon.at(40, false);
    const Box2i box{-30, -30, 31, 31};
    ExactAccumulator acc(box, 2);
    const float huge[2] = {1e30f, 1e-30f};
    const float small[2] = {1e-3f, 1.0f};
    acc.splatOutline(0, 0, stain, huge);
    for (int k = 0; k < 9; ++k) acc.splatOutline(k * 5 - 20, 25, stain, small);
    std::vector<float> out(size_t(box.area()) * 2);
    acc.resolve(out.data(), 2, size_t(box.width()) * 2);
    const std::vector<float> alone = splatOne(box, nullptr, &stain);
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) {
            const size_t i = size_t(y - box.y0) * size_t(box.width()) + size_t(x - box.x0);
            if (alone[i] == 0) EXPECT_LT(std::fabs(out[i * 2]), 1.0f) << x << ", " << y;
            else EXPECT_GE(out[i * 2], 1e30f);
        }
}

}  // namespace
}  // namespace filmcomp::kernels
