#include "kernel_test_support.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <functional>
#include <iterator>
#include <limits>
#include <ostream>
#include <random>
#include <stdexcept>

namespace filmcomp::kernels {
namespace {

using kernel_test::covers;
using kernel_test::polygon;
using kernel_test::randomImage;
using kernel_test::scatterExact;
using kernel_test::scatterReference;
using kernel_test::Source;
using kernel_test::TestImage;

// Every pixel of `image` as a source, each with a random level of the bank.
std::vector<Source> randomLevels(const TestImage& image, const StainBank& bank, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> level(0, bank.levels() - 1);
    std::vector<Source> sources;
    for (int y = image.box.y0; y < image.box.y1; ++y)
        for (int x = image.box.x0; x < image.box.x1; ++x)
            sources.push_back({x, y, &bank.stain(level(rng))});
    return sources;
}

// Asserts out == reference within float rounding: relative 1e-6, absolute 1e-30.
void expectMatchesReference(const TestImage& out, const std::vector<double>& reference) {
    ASSERT_EQ(out.pixels.size(), reference.size());
    size_t mismatches = 0;
    for (size_t i = 0; i < reference.size(); ++i) {
        const double tolerance = 1e-6 * std::abs(reference[i]) + 1e-30;
        if (std::abs(double(out.pixels[i]) - reference[i]) > tolerance && mismatches++ < 5)
            ADD_FAILURE() << "value " << i << " of box " << out.box << ": " << out.pixels[i]
                          << " != reference " << reference[i];
    }
    EXPECT_EQ(mismatches, 0u);
}

struct ShapeCase {
    const char* name;
    std::function<ApertureShape()> make;
};

void PrintTo(const ShapeCase& shape, std::ostream* os) { *os << shape.name; }

class SpanScatter : public ::testing::TestWithParam<ShapeCase> {};

TEST_P(SpanScatter, MatchesTheBruteForceReference) {
    const ApertureShape shape = GetParam().make();
    const StainBank bank(shape, 130, 24);  // the biggest stains exceed the 96 x 80 image
    const TestImage image = randomImage({0, 0, 96, 80}, 4, 11);
    const std::vector<Source> sources = randomLevels(image, bank, 12);
    // Inside the image (sources beyond its borders contribute) and beyond it on every side.
    for (const Box2i& box : {Box2i{13, 9, 81, 67}, Box2i{-20, -10, 110, 95}, Box2i{90, 0, 96, 3}})
        expectMatchesReference(scatterExact(box, image, sources),
                               scatterReference(box, image, sources));
}

INSTANTIATE_TEST_SUITE_P(
    Apertures, SpanScatter,
    ::testing::Values(
        ShapeCase{"pentagon", [] { return polygon(5, 0, 0); }},
        ShapeCase{"pentagonHalfRound", [] { return polygon(5, 18, 0.5); }},
        ShapeCase{"pentagonRound", [] { return polygon(5, 0, 1); }},
        ShapeCase{"hexagon", [] { return polygon(6, 0, 0); }},
        ShapeCase{"hexagonHalfRound", [] { return polygon(6, 30, 0.5); }},
        ShapeCase{"hexagonRound", [] { return polygon(6, 0, 1); }},
        ShapeCase{"octagon", [] { return polygon(8, 0, 0); }},
        ShapeCase{"octagonHalfRound", [] { return polygon(8, 11, 0.5); }},
        ShapeCase{"octagonRound", [] { return polygon(8, 0, 1); }},
        ShapeCase{"circle", [] { return polygon(0); }},
        ShapeCase{"star", [] { return ApertureShape::fromBezier(kernel_test::starPath()); }},
        ShapeCase{"ringMask", [] { return kernel_test::ringMask(45, 0.45, 0.95); }}),
    [](const ::testing::TestParamInfo<ShapeCase>& info) { return std::string(info.param.name); });

TEST(ExactAccumulator, WeightedSpansMatchTheReference) {
    // A flare-like stain: a weight profile along a ray, several weights per row.
    const Stain ray = stainFromSpans({{0, -30, -10, 0.25f}, {0, -10, 10, 1.0f}, {0, 10, 30, 0.25f},
                                      {1, -3, 3, 0.5f}, {-1, -3, 3, 0.5f}, {-6, 2, 5, 3.0f}});
    const TestImage image = randomImage({0, 0, 70, 40}, 3, 21);
    std::vector<Source> sources;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 70; ++x) sources.push_back({x, y, &ray});
    const Box2i box{5, 3, 64, 37};
    expectMatchesReference(scatterExact(box, image, sources), scatterReference(box, image, sources));
}

TEST(ExactAccumulator, GenericChannelCountsMatchTheReference) {
    const StainBank bank(polygon(6, 0, 0.3), 40, 9);
    for (int channels : {1, 2, 6, 16}) {
        const TestImage image = randomImage({0, 0, 50, 40}, channels, uint32_t(channels));
        const std::vector<Source> sources = randomLevels(image, bank, 5);
        const Box2i box{-4, 6, 47, 44};
        expectMatchesReference(scatterExact(box, image, sources),
                               scatterReference(box, image, sources));
    }
}

TEST(ExactAccumulator, AddSpanClipsToTheBox) {
    const Box2i box{10, 20, 30, 25};
    ExactAccumulator acc(box, 2);
    std::vector<double> reference(size_t(box.area()) * 2);
    const float value[2] = {1.5f, -0.25f};
    struct Row { int y, x0, x1; float weight; };
    for (const Row& r : {Row{20, 0, 100, 1.0f}, Row{22, 12, 15, 2.0f}, Row{24, 29, 31, 0.5f},
                         Row{19, 10, 20, 1.0f}, Row{25, 10, 20, 1.0f}, Row{23, 30, 40, 1.0f},
                         Row{23, 5, 10, 1.0f}, Row{21, 18, 14, 1.0f}}) {
        acc.addSpan(r.y, r.x0, r.x1, value, r.weight);
        const Stain single = stainFromSpans({{0, r.x0, r.x1, r.weight}});
        referenceSplat(reference.data(), box, 2, 0, r.y, single, value);
    }
    TestImage out(box, 2);
    acc.resolve(out.pixels.data(), 2, size_t(box.width()) * 2);
    expectMatchesReference(out, reference);
}

TEST(ExactAccumulator, QuantisedValuesCanBeAddedToManyRows) {
    const Box2i box{0, 0, 8, 4};
    ExactAccumulator direct(box, 4), quantised(box, 4);
    const float values[4] = {1.0f, 1e-30f, 0.0f, -3e20f};
    const ExactAccumulator::Quantised q = quantised.quantise(values, 0.5f);
    EXPECT_EQ(q.groups, 3);  // 0.5, 5e-31 and -1.5e20 lie in three bands; zero in none
    const float zeros[4] = {0, 0, -0.0f, 0};
    EXPECT_EQ(quantised.quantise(zeros).groups, 0);
    for (int y = 0; y < 4; ++y) {
        quantised.addSpan(y, y, 8 - y, q);
        direct.addSpan(y, y, 8 - y, values, 0.5f);
    }
    std::vector<float> a(8 * 4 * 4), b(a.size());
    quantised.resolve(a.data(), 4, 32);
    direct.resolve(b.data(), 4, 32);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
    EXPECT_EQ(a[4 * 3 + 1], 0.5f * 1e-30f);
    EXPECT_EQ(a[4 * 3 + 3], -1.5e20f);
}

// The same region as one box or as uneven tiles, with sources in different orders: every float
// must come out bit-identical.
TEST(ExactAccumulator, TileSplitAndSourceOrderDoNotChangeABit) {
    const StainBank bank(polygon(7, 5, 0.4), 70, 16);
    const TestImage image = randomImage({0, 0, 96, 80}, 4, 31);
    std::vector<Source> sources = randomLevels(image, bank, 32);
    const Box2i region{-8, -8, 104, 88};
    const TestImage whole = scatterExact(region, image, sources);

    struct Cuts { std::vector<int> x, y; };
    for (const Cuts& cuts : {Cuts{{-8, 37, 104}, {-8, 50, 88}}, Cuts{{-8, 5, 61, 104}, {-8, 27, 31, 88}}}) {
        TestImage tiled(region, 4);
        std::mt19937 rng(uint32_t(cuts.x.size()));
        for (size_t i = 0; i + 1 < cuts.x.size(); ++i)
            for (size_t j = 0; j + 1 < cuts.y.size(); ++j) {
                const Box2i tile{cuts.x[i], cuts.y[j], cuts.x[i + 1], cuts.y[j + 1]};
                std::shuffle(sources.begin(), sources.end(), rng);
                ExactAccumulator acc(tile, 4);
                for (const Source& s : sources) acc.splat(s.x, s.y, *s.stain, image.pixel(s.x, s.y));
                acc.resolve(tiled.pixel(tile.x0, tile.y0), 4, size_t(region.width()) * 4);
            }
        EXPECT_EQ(std::memcmp(whole.pixels.data(), tiled.pixels.data(),
                              whole.pixels.size() * sizeof(float)),
                  0)
            << (cuts.x.size() - 1) * (cuts.y.size() - 1) << " tiles";
    }
}

TEST(ExactAccumulator, ResetStartsAFreshTileInTheSameMemory) {
    const Stain stain = rasterizeStain(polygon(6), 9);
    const float big[3] = {1e30f, 2.0f, 1e-20f}, small[3] = {0.25f, 0.5f, 0.75f};
    ExactAccumulator reused({0, 0, 20, 20}, 3);
    reused.splat(10, 10, stain, big);
    reused.reset({5, 5, 17, 14});
    reused.splat(9, 8, stain, small);
    ExactAccumulator fresh({5, 5, 17, 14}, 3);
    fresh.splat(9, 8, stain, small);
    std::vector<float> a(12 * 9 * 3), b(a.size());
    reused.resolve(a.data(), 3, 36);
    fresh.resolve(b.data(), 3, 36);
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0);
}

// 1e30 and 65504 (half float max) highlights among 1e-3: outside their stains nothing of them
// may remain, to the bit, and nothing may go negative.
TEST(ExactAccumulator, HighlightsLeaveNoResidueOutsideTheirStains) {
    const Stain stain = rasterizeStain(polygon(6), 200);
    const Box2i box{0, 0, 400, 300};
    TestImage image(box, 4);
    std::fill(image.pixels.begin(), image.pixels.end(), 1e-3f);
    const TestImage without = image;
    struct Highlight { int x, y; float value; };
    const Highlight highlights[] = {{120, 110, 1e30f}, {260, 190, 65504.0f}};
    for (const Highlight& h : highlights) std::fill_n(image.pixel(h.x, h.y), 4, h.value);

    std::vector<Source> sources;
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) sources.push_back({x, y, &stain});
    const TestImage lit = scatterExact(box, image, sources);
    const TestImage dark = scatterExact(box, without, sources);

    int outside = 0;
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) {
            const float* p = lit.pixel(x, y);
            for (int c = 0; c < 4; ++c) ASSERT_GE(p[c], 0.0f) << x << ", " << y;
            bool inStain = false;
            for (const Highlight& h : highlights) inStain = inStain || covers(stain, x - h.x, y - h.y);
            if (inStain) {
                ASSERT_GE(p[0], 65504.0f);
                continue;
            }
            ++outside;
            ASSERT_EQ(std::memcmp(p, dark.pixel(x, y), 4 * sizeof(float)), 0)
                << x << ", " << y << ": " << p[0] << " vs " << dark.pixel(x, y)[0];
        }
    EXPECT_GT(outside, 30000);
    EXPECT_EQ(lit.pixel(120, 110)[0], 1e30f);  // 1e30 swallows the 1e-3s: float rounding
}

TEST(ExactAccumulator, TinyValuesStayExactBesideOne) {
    const Stain stain = rasterizeStain(polygon(6), 9);  // covers dx -4..4 on row 0
    const Box2i box{0, 0, 40, 20};
    ExactAccumulator acc(box, 2);
    const float one[2] = {1.0f, 1e-30f}, tiny[2] = {1e-30f, 1.0f};
    acc.splat(10, 10, stain, one);
    acc.splat(16, 10, stain, tiny);
    TestImage out(box, 2);
    acc.resolve(out.pixels.data(), 2, 80);
    EXPECT_EQ(out.pixel(8, 10)[0], 1.0f);
    EXPECT_EQ(out.pixel(8, 10)[1], 1e-30f);   // a tiny channel beside a 1.0 channel
    EXPECT_EQ(out.pixel(18, 10)[0], 1e-30f);  // a tiny pixel where 1.0's stain does not reach
    EXPECT_EQ(out.pixel(18, 10)[1], 1.0f);
    EXPECT_EQ(out.pixel(13, 10)[0], 1.0f);
    EXPECT_EQ(out.pixel(13, 10)[1], 1.0f);
    EXPECT_EQ(out.pixel(30, 10)[0], 0.0f);
}

// Random finite floats of every magnitude, denormals included.
std::vector<float> randomFiniteFloats(size_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<float> values;
    while (values.size() < count) {
        const uint32_t bits = rng();
        float v;
        std::memcpy(&v, &bits, sizeof v);
        if (std::isfinite(v)) values.push_back(v);
    }
    return values;
}

// One contribution per pixel must come back bit for bit, whatever its magnitude.
TEST(ExactAccumulator, EveryFiniteFloatRoundTrips) {
    const Box2i box{0, 0, 256, 1};
    ExactAccumulator acc(box, 4);
    std::vector<float> in = randomFiniteFloats(256 * 4, 41), out(in.size());
    const float special[] = {FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN, 1e-30f, 1e30f, 65504.0f, 1.0f,
                             std::numeric_limits<float>::denorm_min(), -0.0f};
    std::copy(std::begin(special), std::end(special), in.begin());
    for (int round = 0; round < 100; ++round) {
        acc.reset(box);
        for (int x = 0; x < 256; ++x) acc.addSpan(0, x, x + 1, &in[size_t(x) * 4]);
        acc.resolve(out.data(), 4, out.size());
        for (size_t i = 0; i < in.size(); ++i)
            ASSERT_EQ(out[i], in[i] == 0 ? 0.0f : in[i]) << "round " << round << " value " << i;
        in = randomFiniteFloats(in.size(), uint32_t(round));
    }
}

// Two contributions to one pixel: each band total is exact, so the only rounding left is the
// double sum and the float conversion.
TEST(ExactAccumulator, PairsSumWithOnlyTheFinalRounding) {
    const Box2i box{0, 0, 512, 1};
    ExactAccumulator acc(box, 1);
    const std::vector<float> a = randomFiniteFloats(512, 51), b = randomFiniteFloats(512, 52);
    for (int x = 0; x < 512; ++x) {
        acc.addSpan(0, x, x + 1, &a[size_t(x)]);
        acc.addSpan(0, x, x + 1, &b[size_t(x)]);
    }
    std::vector<float> out(512);
    acc.resolve(out.data(), 1, 512);
    for (size_t i = 0; i < out.size(); ++i) {
        const double sum = double(a[i]) + double(b[i]);
        const float expected = float(std::clamp(sum, -double(FLT_MAX), double(FLT_MAX)));
        ASSERT_EQ(out[i], expected) << a[i] << " + " << b[i];
    }
}

TEST(ExactAccumulator, DenormalsAddUpExactly) {
    const Stain identity = rasterizeStain(polygon(6), 0);
    ExactAccumulator acc({0, 0, 1, 1}, 1);
    const float smallest = std::numeric_limits<float>::denorm_min();
    for (int i = 0; i < 1000; ++i) acc.splat(0, 0, identity, &smallest);
    float out = 0;
    acc.resolve(&out, 1, 1);
    EXPECT_EQ(out, 1000 * smallest);
}

TEST(ExactAccumulator, OppositeValuesCancelExactly) {
    const Stain a = rasterizeStain(polygon(5), 31), b = rasterizeStain(polygon(0), 31);
    const Box2i box{0, 0, 60, 60};
    ExactAccumulator acc(box, 1);
    const float plus = 1e30f, minus = -1e30f, small = 3e-7f;
    acc.splat(30, 30, a, &plus);
    acc.splat(31, 29, b, &small);
    acc.splat(30, 30, a, &minus);
    TestImage out(box, 1);
    acc.resolve(out.pixels.data(), 1, 60);
    for (int y = 0; y < 60; ++y)
        for (int x = 0; x < 60; ++x)
            ASSERT_EQ(out.pixel(x, y)[0], covers(b, x - 31, y - 29) ? small : 0.0f) << x << ", " << y;
}

// A long row: difference buffers in floating point would drift along 4096 columns; the
// coverage-normalised result must stay 0.5 to the right end.
TEST(ExactAccumulator, LongRowsKeepTheirPrecision) {
    const Stain stain = rasterizeStain(polygon(6), 200);
    const Box2i image{0, 0, 4096, 4};
    const Box2i box{0, -90, 4096, 94};
    ExactAccumulator acc(box, 2);
    const float value[2] = {0.5f, 1.0f};  // value, coverage
    for (int y = image.y0; y < image.y1; ++y)
        for (int x = image.x0; x < image.x1; ++x) acc.splat(x, y, stain, value);
    TestImage out(box, 2);
    acc.resolve(out.pixels.data(), 2, size_t(box.width()) * 2);
    int covered = 0;
    for (int y = box.y0; y < box.y1; ++y)
        for (int x = box.x0; x < box.x1; ++x) {
            const float* p = out.pixel(x, y);
            if (p[1] == 0) continue;
            ++covered;
            ASSERT_NEAR(p[0] / p[1], 0.5, 0.5e-6) << x << ", " << y;
            ASSERT_EQ(p[1], std::floor(p[1])) << x << ", " << y;  // a whole number of stains
        }
    EXPECT_GT(covered, 4096 * 170);
    int rightEnd = 0;  // how many stains cover the last pixel of the source rows
    for (int y = image.y0; y < image.y1; ++y)
        for (int x = image.x0; x < image.x1; ++x) rightEnd += covers(stain, 4095 - x, 0 - y);
    EXPECT_EQ(out.pixel(4095, 0)[1], float(rightEnd));
    EXPECT_EQ(out.pixel(4095, 0)[0], 0.5f * float(rightEnd));
}

TEST(ExactAccumulator, ResolveSaturatesAndHonoursStrides) {
    const Box2i box{0, 0, 2, 2};
    ExactAccumulator acc(box, 3);
    const float values[3] = {3e38f, -3e38f, 1.0f};
    for (int i = 0; i < 4; ++i) acc.addSpan(0, 0, 2, values);
    acc.addSpan(1, 1, 2, values);
    // Pixels 5 floats apart, rows 13 floats apart: the gaps must stay untouched.
    std::vector<float> out(26, -7.0f);
    acc.resolve(out.data(), 5, 13);
    EXPECT_EQ(out[0], FLT_MAX);
    EXPECT_EQ(out[1], -FLT_MAX);
    EXPECT_EQ(out[2], 4.0f);
    EXPECT_EQ(out[5 + 2], 4.0f);
    EXPECT_EQ(out[13 + 0], 0.0f);
    EXPECT_EQ(out[13 + 5 + 0], 3e38f);
    EXPECT_EQ(out[13 + 5 + 2], 1.0f);
    for (size_t i : {3u, 4u, 8u, 9u, 10u, 11u, 12u, 16u, 17u, 21u, 22u, 23u, 24u, 25u})
        EXPECT_EQ(out[i], -7.0f) << i;
}

TEST(ExactAccumulator, RejectsBadChannelCounts) {
    EXPECT_THROW(ExactAccumulator({0, 0, 4, 4}, 0), std::invalid_argument);
    EXPECT_THROW(ExactAccumulator({0, 0, 4, 4}, ExactAccumulator::kMaxChannels + 1),
                 std::invalid_argument);
}

}  // namespace
}  // namespace filmcomp::kernels
