#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

namespace filmcomp::kernels {
namespace {

using kernel_test::kPi;
using kernel_test::polygon;
using kernel_test::starPath;

TEST(PolygonAperture, CornersLieOnTheUnitCircleCounterClockwise) {
    const BezierPath path = polygonAperture(6, 30, 0);
    ASSERT_EQ(path.points.size(), 18u);
    for (int k = 0; k < 6; ++k) {
        const double angle = (30 + k * 60) * kPi / 180;
        EXPECT_NEAR(path.points[size_t(3 * k)].x, std::cos(angle), 1e-12);
        EXPECT_NEAR(path.points[size_t(3 * k)].y, std::sin(angle), 1e-12);
    }
    // Straight blades: control points at 1/3 and 2/3 of the chord.
    const Vec2 a = path.points[0], third = path.points[1], b = path.points[3];
    EXPECT_NEAR(third.x, a.x + (b.x - a.x) / 3, 1e-12);
    EXPECT_NEAR(third.y, a.y + (b.y - a.y) / 3, 1e-12);
}

TEST(PolygonAperture, RoundBladesUseCircularArcHandles) {
    const BezierPath path = polygonAperture(4, 0, 1);
    // From corner (1, 0) the handle goes straight up by 4/3 tan(90deg / 4).
    EXPECT_NEAR(path.points[1].x, 1.0, 1e-12);
    EXPECT_NEAR(path.points[1].y, 4.0 / 3.0 * std::tan(kPi / 8), 1e-12);
    const BezierPath half = polygonAperture(4, 0, 0.5);
    const BezierPath flat = polygonAperture(4, 0, 0);
    EXPECT_NEAR(half.points[1].y, (flat.points[1].y + path.points[1].y) / 2, 1e-12);
}

TEST(PolygonAperture, CircleIsEightArcs) {
    const BezierPath circle = polygonAperture(0, 45, 0);
    ASSERT_EQ(circle.points.size(), 24u);
    EXPECT_NEAR(circle.points[0].x, 1.0, 1e-12);  // rotation ignored
    const ApertureShape shape = ApertureShape::fromBezier(circle);
    for (int k = 0; k < 360; k += 7) {
        const double a = k * kPi / 180;
        EXPECT_TRUE(shape.inside(0.999 * std::cos(a), 0.999 * std::sin(a))) << k;
        EXPECT_FALSE(shape.inside(1.001 * std::cos(a), 1.001 * std::sin(a))) << k;
    }
}

TEST(PolygonAperture, RejectsBadParameters) {
    EXPECT_THROW(polygonAperture(1, 0, 0), std::invalid_argument);
    EXPECT_THROW(polygonAperture(2, 0, 0), std::invalid_argument);
    EXPECT_THROW(polygonAperture(-5, 0, 0), std::invalid_argument);
    EXPECT_THROW(polygonAperture(6, 0, 1.5), std::invalid_argument);
    EXPECT_THROW(polygonAperture(6, 0, -0.1), std::invalid_argument);
    EXPECT_THROW(polygonAperture(6, 0, std::nan("")), std::invalid_argument);
    EXPECT_THROW(polygonAperture(6, INFINITY, 0), std::invalid_argument);
}

TEST(ApertureShape, HexagonHasAFlatTopAtRotationZero) {
    const ApertureShape hexagon = polygon(6);
    const double apothem = std::cos(kPi / 6);
    EXPECT_TRUE(hexagon.inside(0, 0));
    EXPECT_TRUE(hexagon.inside(0.99, 0));
    EXPECT_TRUE(hexagon.inside(-0.99, 0));
    EXPECT_TRUE(hexagon.inside(0, apothem - 1e-3));
    EXPECT_FALSE(hexagon.inside(0, apothem + 1e-3));
    EXPECT_FALSE(hexagon.inside(0, -apothem - 1e-3));
    const ApertureShape turned = polygon(6, 30);
    EXPECT_TRUE(turned.inside(0, 0.99));
    EXPECT_FALSE(turned.inside(0.99, 0));
}

TEST(ApertureShape, StarHasTwoSpansOnRowsThroughItsArms) {
    const ApertureShape star = ApertureShape::fromBezier(starPath());
    std::vector<double> crossings;
    star.rowCrossings(0.6, crossings);  // through the top arm only: one span
    EXPECT_EQ(crossings.size(), 2u);
    star.rowCrossings(-0.5, crossings);  // through both lower arms
    EXPECT_EQ(crossings.size(), 4u);
    EXPECT_FALSE(star.inside(0, -0.5));  // the notch between the lower arms
    EXPECT_TRUE(star.inside(0, 0));
}

TEST(ApertureShape, InsideAgreesWithRowCrossings) {
    const ApertureShape shapes[] = {ApertureShape::fromBezier(starPath()), polygon(5, 12, 0.5),
                                    kernel_test::ringMask(37, 0.3, 0.8)};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
    std::vector<double> crossings;
    for (const ApertureShape& shape : shapes)
        for (int i = 0; i < 20000; ++i) {
            const double u = coordinate(rng), v = coordinate(rng);
            shape.rowCrossings(v, crossings);
            ASSERT_EQ(crossings.size() % 2, 0u);
            bool inInterval = false;
            for (size_t k = 0; k + 1 < crossings.size(); k += 2)
                inInterval = inInterval || (crossings[k] <= u && u < crossings[k + 1]);
            ASSERT_EQ(shape.inside(u, v), inInterval) << u << ", " << v;
        }
}

TEST(ApertureShape, IsClippedToTheUnitSquare) {
    BezierPath big = polygonAperture(4, 45, 0);
    for (Vec2& p : big.points) p = {p.x * 3, p.y * 3};
    const ApertureShape shape = ApertureShape::fromBezier(big);
    EXPECT_TRUE(shape.inside(1, -1));
    EXPECT_FALSE(shape.inside(1.001, 0));
    EXPECT_FALSE(shape.inside(0, -1.001));
    EXPECT_FALSE(shape.inside(std::nan(""), 0));
}

TEST(ApertureShape, MaskRowZeroIsTheTop) {
    // 4 x 2 mask: top row has only its left half set.
    const ApertureShape shape = ApertureShape::fromMask(4, 2, {1, 1, 0, 0, 0, 0, 0, 0});
    EXPECT_TRUE(shape.inside(-0.75, 0.5));
    EXPECT_TRUE(shape.inside(-0.01, 0.01));
    EXPECT_FALSE(shape.inside(0.25, 0.5));
    EXPECT_FALSE(shape.inside(-0.75, -0.5));
    // Cells include their left and bottom edges.
    EXPECT_TRUE(shape.inside(-1, 0));
    EXPECT_FALSE(shape.inside(0, 0.5));
}

TEST(ApertureShape, DegenerateShapesThrow) {
    BezierPath line;
    for (int i = 0; i < 6; ++i) line.points.push_back({-1 + 0.4 * i, -1 + 0.4 * i});
    EXPECT_THROW(ApertureShape::fromBezier(line), std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromBezier(BezierPath{}), std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromBezier(BezierPath{{{0, 0}, {1, 0}, {0, 1}, {1, 1}}}),
                 std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromBezier(BezierPath{{{0, 0}, {NAN, 0}, {0, 1}}}),
                 std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromMask(2, 2, {0, 0, 0, 0}), std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromMask(2, 2, {1, 1, 1}), std::invalid_argument);
    EXPECT_THROW(ApertureShape::fromMask(0, 0, {}), std::invalid_argument);
    std::vector<uint8_t> pinhole(9000);  // one cell narrower than any area probe: still valid
    pinhole[4500] = 1;
    EXPECT_TRUE(ApertureShape::fromMask(9000, 1, pinhole).inside(1.5 / 9000, 0));
    // A single segment from p0 back to p0 is a valid loop when its control points spread out.
    EXPECT_NO_THROW(ApertureShape::fromBezier(BezierPath{{{0, -0.5}, {1.2, 1}, {-1.2, 1}}}));
}

}  // namespace
}  // namespace filmcomp::kernels
