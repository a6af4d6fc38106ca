// Brightness profiles of stains against hand computations: the weight a pixel should get from
// its distance to the centre (a circle's radius, a hexagon's inscribed radius along a flat's
// normal), and the profile's integral over the disc.
#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include "nodes/kernels/lens_shape.h"

#include <cmath>
#include <map>

namespace filmcomp::kernels {
namespace {

using kernel_test::kPi;
using kernel_test::polygon;

// The weight of offset (dx, dy), read naively from the spans; 0 where none covers it.
double weightAt(const Stain& stain, int dx, int dy) {
    for (const Span& s : stain.spans)
        if (s.dy == dy && dx >= s.x0 && dx < s.x1) return s.weight;
    return 0;
}

// The profile's value at r, by hand: linear between the given points, scaled to a largest of 1.
double byHand(const std::vector<ProfilePoint>& points, double r) {
    double largest = 0;
    for (const ProfilePoint& p : points) largest = std::max(largest, p.w);
    for (size_t k = 1; k < points.size(); ++k)
        if (r <= points[k].r) {
            const ProfilePoint &a = points[k - 1], &b = points[k];
            return (a.w + (r - a.r) / (b.r - a.r) * (b.w - a.w)) / largest;
        }
    return points.back().w / largest;
}

bool sameStain(const Stain& a, const Stain& b) {
    if (a.spans.size() != b.spans.size() || a.weightSum != b.weightSum || a.reach != b.reach) return false;
    for (size_t i = 0; i < a.spans.size(); ++i) {
        const Span &x = a.spans[i], &y = b.spans[i];
        if (x.dy != y.dy || x.x0 != y.x0 || x.x1 != y.x1 || x.weight != y.weight) return false;
    }
    return true;
}

// A constant profile goes through the weighing (it is not the flat preset) and must give back
// every stain of today, coverage and binary, bit for bit; so must the flat preset.
TEST(StainProfile, ConstantProfileGivesTodaysStains) {
    const StainProfile constant = StainProfile::fromPoints({{0, 0.5}, {1, 0.5}});
    ASSERT_FALSE(constant.isFlat());
    EXPECT_TRUE(StainProfile::preset("flat").isFlat());
    for (const ApertureShape& shape : {polygon(0), polygon(6, 10), polygon(5, 0, 0.5)})
        for (StainEdge edge : {StainEdge::Binary, StainEdge::Coverage}) {
            const StainBank today(shape, 60, 24, edge), weighed(shape, 60, 24, edge, constant);
            for (int level = 0; level < today.levels(); ++level)
                EXPECT_TRUE(sameStain(today.stain(level), weighed.stain(level))) << "level " << level;
        }
}

// A large disc: every pixel's weight is the profile at its distance from the centre over the
// radius, to the 1 / kProfileSteps step (half a step of rounding, plus the flattened circle's 1e-5).
TEST(StainProfile, LargeStainFollowsTheProfileAtKnownOffsets) {
    const std::vector<ProfilePoint> points{{0, 0.2}, {0.5, 1}, {0.8, 0.3}, {1, 0.6}};
    const ApertureShape circle = polygon(0);
    const RadialWeights weights(circle, StainProfile::fromPoints(points));
    const double diameter = 401, radius = diameter / 2;
    const Stain stain = rasterizeStain(circle, diameter, &weights);
    for (auto [dx, dy] : std::vector<std::pair<int, int>>{{0, 0}, {50, 0}, {0, -100}, {-71, 71}, {130, 60}, {-190, 20}, {3, 199}}) {
        const double r = std::hypot(dx, dy) / radius;
        EXPECT_NEAR(weightAt(stain, dx, dy), byHand(points, r), 0.5 / kProfileSteps + 1e-4) << dx << "," << dy;
    }
    EXPECT_EQ(weightAt(stain, 0, 0), std::round(0.2 * kProfileSteps) / kProfileSteps);
}

// A hexagon's flats are its outline as much as its corners: along a flat's normal (screen up,
// for corners at 0, 60, ... degrees) r is the distance over the inscribed radius cos 30.
TEST(StainProfile, HexagonFlatsAreTheOutline) {
    const std::vector<ProfilePoint> points{{0, 0}, {1, 1}};  // w = r
    const ApertureShape hexagon = polygon(6);
    const RadialWeights weights(hexagon, StainProfile::fromPoints(points));
    const double diameter = 301, radius = diameter / 2, inscribed = radius * std::cos(kPi / 6);
    const Stain stain = rasterizeStain(hexagon, diameter, &weights);
    for (int k : {20, 65, 100, 125}) {
        EXPECT_NEAR(weightAt(stain, 0, -k), k / inscribed, 0.5 / kProfileSteps + 1e-4) << "up " << k;
        EXPECT_NEAR(weightAt(stain, k, 0), k / radius, 0.5 / kProfileSteps + 1e-4) << "right " << k;
    }
    // The pixel nearest the top flat weighs (nearly) the rim's 1.
    EXPECT_NEAR(weightAt(stain, 0, -int(std::floor(inscribed))), 1.0, 1.0 / kProfileSteps);
}

// The rim preset's anti-aliased stain carries the light of the profile over the disc:
// weightSum = integral of w(r) over it = R^2 * 2 pi * integral of w(r) r dr, piecewise linear w.
// Bound: each pixel's weight is rounded by at most half a step (area / (2 kProfileSteps)), and the disc's
// edge pixels sample w at their centres (at most the perimeter's pixels times the slope).
TEST(StainProfile, RimWeightSumIsTheProfilesIntegral) {
    const StainProfile rim = StainProfile::preset("rim");
    const std::vector<ProfilePoint>& points = rim.points();
    double integral = 0;  // of w(r) r dr over [0, 1]
    for (size_t k = 1; k < points.size(); ++k) {
        const ProfilePoint &a = points[k - 1], &b = points[k];
        const double slope = (b.w - a.w) / (b.r - a.r), w0 = a.w - slope * a.r;  // w = w0 + slope r
        auto antiderivative = [&](double r) { return w0 * r * r / 2 + slope * r * r * r / 3; };
        integral += antiderivative(b.r) - antiderivative(a.r);
    }
    const ApertureShape circle = polygon(0);
    const RadialWeights weights(circle, rim);
    const double diameter = 301, radius = diameter / 2, area = kPi * radius * radius;
    const Stain stain = coverageStain(circle, diameter, &weights);
    const double expected = radius * radius * 2 * kPi * integral;
    const double steepest = (1 - 0.65) / (1 - 0.85);  // of the rim preset, per unit of r
    EXPECT_NEAR(stain.weightSum, expected, area / (2 * kProfileSteps) + 2 * kPi * radius * (steepest / radius));
    // The rounding averages out: in practice far closer than the bound.
    EXPECT_NEAR(stain.weightSum, expected, 0.002 * expected);
}

// Coverage x profile stays a multiple of the quantum, so accumulation stays exact, and a row
// holds few runs: at most two per profile step on either side of the centre, plus edge pixels.
TEST(StainProfile, WeightsAreQuantaAndRowsHaveFewRuns) {
    const ApertureShape hexagon = polygon(6, 7);
    const RadialWeights weights(hexagon, StainProfile::preset("soft"));
    const Stain stain = coverageStain(hexagon, 257.3, &weights);
    std::map<int, int> runsPerRow;
    for (const Span& s : stain.spans) {
        const double q = s.weight / kCoverageQuantum;
        EXPECT_EQ(q, std::round(q));
        EXPECT_GT(s.weight, 0.f);
        ++runsPerRow[s.dy];
    }
    for (auto [dy, runs] : runsPerRow) EXPECT_LE(runs, 2 * kProfileSteps + 1 + 8) << "row " << dy;
}

// Tiny stains grow from the identity continuously with a profile too (the source keeps what its
// dim centre does not get), and a binary stain whose only pixel weighs 0 is the identity.
TEST(StainProfile, SmallStainsStartAtTheIdentity) {
    const ApertureShape circle = polygon(0);
    const RadialWeights rim(circle, StainProfile::preset("rim"));
    EXPECT_TRUE(isIdentity(coverageStain(circle, 1.0, &rim)));
    const Stain justOver = coverageStain(circle, 1.02, &rim);
    EXPECT_EQ(justOver.weightSum, 1.0);
    EXPECT_GT(weightAt(justOver, 0, 0), 0.99);
    const RadialWeights darkCentre(circle, StainProfile::fromPoints({{0, 0}, {1, 1}}));
    EXPECT_TRUE(isIdentity(rasterizeStain(circle, 1.5, &darkCentre)));
}

// The cat's-eye cut keeps the profile's weights of the pixels it keeps.
TEST(StainProfile, CatsEyeCutKeepsTheWeights) {
    const ApertureShape circle = polygon(0);
    const RadialWeights rim(circle, StainProfile::preset("rim"));
    const Stain stain = coverageStain(circle, 81, &rim);
    const Stain cut = cutByCircle(stain, 81, {0.5, 0});
    ASSERT_LT(cut.pixelCount, stain.pixelCount);
    for (const Span& s : cut.spans)
        for (int x = s.x0; x < s.x1; ++x) EXPECT_EQ(s.weight, weightAt(stain, x, s.dy)) << x << "," << s.dy;
}

TEST(StainProfile, MalformedProfilesAreRejected) {
    auto rejects = [](std::vector<ProfilePoint> points) {
        EXPECT_THROW(StainProfile::fromPoints(std::move(points)), std::invalid_argument);
    };
    rejects({{0, 1}});
    rejects({{0.1, 1}, {1, 1}});
    rejects({{0, 1}, {0.9, 1}});
    rejects({{0, 1}, {0.5, 1}, {0.5, 0}, {1, 1}});
    rejects({{0, 1}, {1, -0.1}});
    rejects({{0, 0}, {1, 0}});
    rejects({{0, NAN}, {1, 1}});
    EXPECT_THROW(StainProfile::preset("bubble"), std::invalid_argument);
}

}  // namespace
}  // namespace filmcomp::kernels
