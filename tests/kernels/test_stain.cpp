#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace filmcomp::kernels {
namespace {

using kernel_test::covers;
using kernel_test::kPi;
using kernel_test::polygon;
using kernel_test::ringMask;
using kernel_test::starPath;

TEST(RasterizeStain, FollowsTheSamplingRuleExactly) {
    // The 5 x 5 mask has run boundaries such as -1 + 8/5 = 0.6000000000000001, which a pixel
    // centre 3 * (2/10) = 0.6000000000000001 hits exactly at diameter 10: a rasteriser that
    // rounds (ceil(c / pitch)) instead of applying the rule disagrees there.
    const ApertureShape cross = ApertureShape::fromMask(
        5, 5, {0, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 1, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 1, 0});
    const ApertureShape shapes[] = {polygon(6), polygon(5, 17, 0.5), polygon(0),
                                    ApertureShape::fromBezier(starPath()), ringMask(29, 0.4, 0.9),
                                    cross};
    for (const ApertureShape& shape : shapes)
        for (double diameter : {2.0, 3.5, 10.0, 16.0, 20.0, 41.0, 64.3, 90.0}) {
            const Stain stain = rasterizeStain(shape, diameter);
            const double pitch = 2.0 / diameter;
            const int range = int(diameter) + 2;
            int64_t sampled = 0;
            for (int dy = -range; dy <= range; ++dy)
                for (int dx = -range; dx <= range; ++dx) {
                    const bool in = shape.inside(dx * pitch, -dy * pitch);
                    sampled += in;
                    // An empty sampling falls back to the identity (tested below).
                    if (stain.pixelCount == 1 && dx == 0 && dy == 0) continue;
                    ASSERT_EQ(covers(stain, dx, dy), in)
                        << "diameter " << diameter << " offset " << dx << ", " << dy;
                }
            EXPECT_EQ(stain.pixelCount, std::max<int64_t>(sampled, 1));
        }
}

TEST(RasterizeStain, SpansAreSortedDisjointAndSummarised) {
    const Stain stain = rasterizeStain(ApertureShape::fromBezier(starPath()), 77);
    int64_t pixels = 0;
    int reach = 0, rowsWithTwoSpans = 0;
    for (size_t i = 0; i < stain.spans.size(); ++i) {
        const Span& s = stain.spans[i];
        ASSERT_LT(s.x0, s.x1);
        EXPECT_EQ(s.weight, 1.0f);
        if (i > 0) {
            const Span& prev = stain.spans[i - 1];
            ASSERT_LE(prev.dy, s.dy);
            if (prev.dy == s.dy) {
                ASSERT_LT(prev.x1, s.x0);  // disjoint and not touching (touching ones merge)
                ++rowsWithTwoSpans;
            }
        }
        pixels += s.x1 - s.x0;
        reach = std::max({reach, std::abs(s.dy), std::abs(s.x0), std::abs(s.x1 - 1)});
    }
    EXPECT_GT(rowsWithTwoSpans, 5);
    EXPECT_EQ(stain.pixelCount, pixels);
    EXPECT_EQ(stain.weightSum, double(pixels));
    EXPECT_EQ(stain.reach, reach);
    EXPECT_LE(stain.reach, 77 / 2);
}

TEST(RasterizeStain, TinyDiametersAreTheIdentity) {
    const ApertureShape hexagon = polygon(6);
    for (double diameter : {0.0, 0.5, 1.0}) {
        const Stain stain = rasterizeStain(hexagon, diameter);
        ASSERT_EQ(stain.spans.size(), 1u) << diameter;
        EXPECT_EQ(stain.spans[0].dy, 0);
        EXPECT_EQ(stain.spans[0].x0, 0);
        EXPECT_EQ(stain.spans[0].x1, 1);
        EXPECT_EQ(stain.spans[0].weight, 1.0f);
        EXPECT_EQ(stain.pixelCount, 1);
        EXPECT_EQ(stain.reach, 0);
    }
    EXPECT_GT(rasterizeStain(hexagon, 3).pixelCount, 1);
}

TEST(RasterizeStain, ShapeMissingItsCentreFallsBackToTheIdentity) {
    // At diameter 1.5 only the centre offset is sampled, and the ring's hole is there.
    const Stain stain = rasterizeStain(ringMask(32, 0.5, 0.95), 1.5);
    EXPECT_EQ(stain.pixelCount, 1);
    EXPECT_TRUE(covers(stain, 0, 0));
    const Stain big = rasterizeStain(ringMask(32, 0.5, 0.95), 40);
    EXPECT_FALSE(covers(big, 0, 0));
    EXPECT_TRUE(covers(big, 15, 0));
}

TEST(RasterizeStain, HexagonOrientationInImageCoordinates) {
    const Stain flatTop = rasterizeStain(polygon(6, 0), 41);
    EXPECT_TRUE(covers(flatTop, 20, 0));   // corner along +x
    EXPECT_TRUE(covers(flatTop, -20, 0));  // and along -x
    EXPECT_FALSE(covers(flatTop, 0, -20));  // flat top edge at 20.5 * cos 30 = 17.8 px
    EXPECT_TRUE(covers(flatTop, 0, -17));
    const Stain cornerUp = rasterizeStain(polygon(6, 30), 41);
    EXPECT_TRUE(covers(cornerUp, 0, -20));  // y down: dy = -20 is up
    EXPECT_TRUE(covers(cornerUp, 0, 20));
    EXPECT_FALSE(covers(cornerUp, 20, 0));
}

TEST(RasterizeStain, PentagonAtNinetyDegreesPointsUp) {
    const Stain stain = rasterizeStain(polygon(5, 90), 41);
    EXPECT_TRUE(covers(stain, 0, -20));   // corner up
    EXPECT_FALSE(covers(stain, 0, 20));   // flat bottom at 20.5 * cos 36 = 16.6 px
    EXPECT_TRUE(covers(stain, 0, 16));
    EXPECT_FALSE(covers(stain, 0, 17));
}

TEST(RasterizeStain, FullyRoundBladesMatchACircle) {
    const int64_t circle = rasterizeStain(polygon(0), 101).pixelCount;
    for (int blades : {5, 6, 8}) {
        const int64_t round = rasterizeStain(polygon(blades, 10, 1), 101).pixelCount;
        EXPECT_NEAR(double(round), double(circle), 0.01 * double(circle)) << blades;
    }
}

TEST(RasterizeStain, PixelCountApproximatesTheArea) {
    const double diameter = 101, radius = diameter / 2;
    for (int blades : {5, 6, 8}) {
        const double area = blades / 2.0 * radius * radius * std::sin(2 * kPi / blades);
        const double count = double(rasterizeStain(polygon(blades, 7), diameter).pixelCount);
        EXPECT_NEAR(count, area, 0.02 * area) << blades;
    }
    const double circle = double(rasterizeStain(polygon(0), diameter).pixelCount);
    EXPECT_NEAR(circle, kPi * radius * radius, 0.01 * kPi * radius * radius);
}

TEST(RasterizeStain, LargestDiameterStaysInItsBox) {
    BezierPath square = polygonAperture(4, 45, 0);
    for (Vec2& p : square.points) p = {p.x * 2, p.y * 2};  // beyond the unit square: clipped
    const Stain stain = rasterizeStain(ApertureShape::fromBezier(square), kMaxStainDiameter);
    EXPECT_EQ(stain.reach, 1024);
    EXPECT_EQ(stain.pixelCount, 2049 * 2049);
}

TEST(RasterizeStain, RejectsBadDiameters) {
    const ApertureShape hexagon = polygon(6);
    EXPECT_THROW(rasterizeStain(hexagon, 2048.5), std::invalid_argument);
    EXPECT_THROW(rasterizeStain(hexagon, -1), std::invalid_argument);
    EXPECT_THROW(rasterizeStain(hexagon, std::nan("")), std::invalid_argument);
    EXPECT_THROW(rasterizeStain(hexagon, INFINITY), std::invalid_argument);
}

TEST(StainFromSpans, SortsDropsEmptySpansAndSumsWeights) {
    const Stain stain = stainFromSpans(
        {{2, -3, 4, 0.5f}, {-1, 0, 1, 2.0f}, {2, -9, -5, 1.0f}, {0, 3, 3, 1.0f}});
    ASSERT_EQ(stain.spans.size(), 3u);
    EXPECT_EQ(stain.spans[0].dy, -1);
    EXPECT_EQ(stain.spans[1].x0, -9);
    EXPECT_EQ(stain.spans[2].x0, -3);
    EXPECT_EQ(stain.pixelCount, 1 + 4 + 7);
    EXPECT_DOUBLE_EQ(stain.weightSum, 2.0 + 4.0 + 3.5);
    EXPECT_EQ(stain.reach, 9);
}

TEST(StainBank, DiametersAndNearestLevels) {
    const StainBank bank(polygon(6), 100, 11);  // levels every 10 px
    EXPECT_EQ(bank.levels(), 11);
    EXPECT_DOUBLE_EQ(bank.diameter(0), 0);
    EXPECT_DOUBLE_EQ(bank.diameter(3), 30);
    EXPECT_DOUBLE_EQ(bank.diameter(10), 100);
    EXPECT_EQ(bank.levelFor(0), 0);
    EXPECT_EQ(bank.levelFor(14.9), 1);
    EXPECT_EQ(bank.levelFor(15), 2);  // ties round up
    EXPECT_EQ(bank.levelFor(30), 3);
    EXPECT_EQ(bank.levelFor(-5), 0);
    EXPECT_EQ(bank.levelFor(1e9), 10);
    EXPECT_EQ(bank.levelFor(INFINITY), 10);
    EXPECT_EQ(bank.levelFor(std::nan("")), 0);
    for (int level = 0; level < bank.levels(); ++level)
        EXPECT_EQ(bank.levelFor(bank.diameter(level)), level);
    EXPECT_EQ(bank.stain(0).pixelCount, 1);
    EXPECT_THROW(bank.stain(11), std::out_of_range);
}

TEST(StainBank, PixelCountsGrowWithTheLevel) {
    for (const ApertureShape& shape : {polygon(6), polygon(0), polygon(5, 33, 0.5)}) {
        const StainBank bank(shape, 256, 256);
        int maxReach = 0;
        for (int level = 1; level < bank.levels(); ++level) {
            ASSERT_GE(bank.stain(level).pixelCount, bank.stain(level - 1).pixelCount) << level;
            maxReach = std::max(maxReach, bank.stain(level).reach);
        }
        EXPECT_EQ(bank.maxReach(), maxReach);
        EXPECT_LE(bank.maxReach(), 128);  // 128 only if a boundary point lands on a pixel
        EXPECT_GE(bank.maxReach(), 126);
    }
}

TEST(StainBank, ZeroMaxDiameterIsAllIdentity) {
    const StainBank bank(polygon(6), 0, 4);
    EXPECT_EQ(bank.levelFor(0), 0);
    EXPECT_EQ(bank.stain(bank.levelFor(12)).pixelCount, 1);
    EXPECT_EQ(bank.maxReach(), 0);
}

TEST(StainBank, RejectsBadArguments) {
    EXPECT_THROW(StainBank(polygon(6), 10, 1), std::invalid_argument);
    EXPECT_THROW(StainBank(polygon(6), 4096, 8), std::invalid_argument);
    EXPECT_THROW(StainBank(polygon(6), -1, 8), std::invalid_argument);
    EXPECT_THROW(StainBank(polygon(6), std::nan(""), 8), std::invalid_argument);
}

}  // namespace
}  // namespace filmcomp::kernels
