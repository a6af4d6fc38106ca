// Colour management: the shipped OCIO config against the published transfer formulas, the
// ColorSpace node in a graph, and which config is used ($OCIO or the shipped one).
#include "tests/test_util.h"

#include "nodes/color_transform.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

namespace {

using filmcomp::Engine;
using filmcomp::Error;
using filmcomp::GraphBuilder;
using filmcomp::ImageBuffer;
using filmcomp::ImageInfo;
using filmcomp::RenderOptions;
using filmcomp::Value;
using filmcomp::nodes::ColorChannels;
using filmcomp::nodes::ColorTransform;
using filmcomp::nodes::loadOcioConfig;
using filmcomp::testing::TempDir;
using ::testing::HasSubstr;

// IEC 61966-2-1 and ITU-R BT.709, as published (piecewise, with their own break points).
double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double linearToSrgb(double l) { return l <= 0.0031308 ? l * 12.92 : 1.055 * std::pow(l, 1 / 2.4) - 0.055; }
double rec709ToLinear(double v) { return v < 0.081 ? v / 4.5 : std::pow((v + 0.099) / 1.099, 1 / 0.45); }
double linearToRec709(double l) { return l < 0.018 ? l * 4.5 : 1.099 * std::pow(l, 0.45) - 0.099; }

const ImageInfo kRgbaz = [] {
    ImageInfo info;
    info.channels = {"R", "G", "B", "A", "Z"};
    return info;
}();

// A ramp from 0 to 4 (so over-range values too) in R, G, B, each channel a different point
// of it, with A and Z holding values no colour transform may touch.
ImageBuffer ramp() {
    constexpr int n = 4097;
    ImageBuffer image(filmcomp::Box2i(0, 0, n, 1), 5);
    for (int x = 0; x < n; ++x) {
        float* p = image.pixel(x, 0);
        for (int c = 0; c < 3; ++c) p[c] = float((x + c * 1000) % n) / 1024.0f;
        p[3] = 0.5f + float(x) * 1e-4f;
        p[4] = 1000.0f - float(x);
    }
    return image;
}

// Applies `from` -> `to` to the ramp and checks every colour value against `formula`, within
// `tolerance` (relative above 1), wherever `checked(input)`; A and Z must come back bit-exact.
void expectMatches(const std::string& from, const std::string& to, double (*formula)(double),
                   double tolerance, bool (*checked)(double) = [](double) { return true; }) {
    const ImageBuffer input = ramp();
    ImageBuffer output = input;
    ColorTransform(from, to).apply(output, ColorChannels::of(kRgbaz));
    int compared = 0;
    for (int x = 0; x < input.box().width(); ++x) {
        const float* in = input.pixel(x, 0);
        const float* out = output.pixel(x, 0);
        for (int c = 0; c < 3; ++c) {
            if (!checked(in[c])) continue;
            const double expected = formula(in[c]);
            ASSERT_NEAR(out[c], expected, tolerance * std::max(1.0, std::fabs(expected)))
                << from << " -> " << to << " at " << in[c];
            ++compared;
        }
        ASSERT_EQ(out[3], in[3]);
        ASSERT_EQ(out[4], in[4]);
    }
    EXPECT_GT(compared, 3000);
}

TEST(ColorTransform, SrgbToLinearMatchesTheFormula) { expectMatches("sRGB", "linear", srgbToLinear, 1e-5); }

TEST(ColorTransform, LinearToSrgbMatchesTheFormula) { expectMatches("linear", "sRGB", linearToSrgb, 1e-5); }

// BT.709's two pieces do not meet (4.5 * 0.018 = 0.081, the power curve gives 0.0812 there);
// OCIO's ExponentWithLinear keeps the power curve and the 0.081 break but makes the toe meet it,
// with slope 4.514 instead of 4.5. So the curve matches to 1e-5 above the break, and the toe
// within 0.31 %.
TEST(ColorTransform, Rec709MatchesTheFormulaAboveTheToe) {
    expectMatches("Rec.709", "linear", rec709ToLinear, 1e-5, [](double v) { return v >= 0.081; });
    expectMatches("linear", "Rec.709", linearToRec709, 1e-5, [](double l) { return l >= 0.0181; });
}

TEST(ColorTransform, Rec709ToeIsLinearWithinItsSlopeChange) {
    const float v = 0.05f;
    ImageBuffer pixel(filmcomp::Box2i(0, 0, 1, 1), 5);
    pixel.data()[0] = v;
    ColorTransform("Rec.709", "linear").apply(pixel, ColorChannels::of(kRgbaz));
    EXPECT_NEAR(pixel.data()[0] / rec709ToLinear(v), 1.0, 0.0031);
    EXPECT_NE(pixel.data()[0], float(rec709ToLinear(v)));  // the documented deviation
}

TEST(ColorTransform, AcesCgRoundTrip) {
    const ImageBuffer input = ramp();
    ImageBuffer output = input;
    ColorTransform("linear", "ACEScg").apply(output, ColorChannels::of(kRgbaz));
    EXPECT_GT(std::fabs(output.data()[5 * 3000] - input.data()[5 * 3000]), 1e-3);  // it did convert
    ColorTransform("ACEScg", "linear").apply(output, ColorChannels::of(kRgbaz));
    for (size_t i = 0; i < input.pixelCount() * 5; ++i)
        ASSERT_NEAR(output.data()[i], input.data()[i], 1e-5 * std::max(1.0f, input.data()[i])) << i;
}

TEST(ColorTransform, AcesCgPrimariesAndWhite) {
    // Rec.709 red in AP1 (Bradford-adapted to the ACES white); white stays white.
    ImageBuffer pixels(filmcomp::Box2i(0, 0, 2, 1), 5);
    const float rgb[2][3] = {{1, 0, 0}, {1, 1, 1}};
    for (int x = 0; x < 2; ++x) std::copy(rgb[x], rgb[x] + 3, pixels.pixel(x, 0));
    ColorTransform("linear", "ACEScg").apply(pixels, ColorChannels::of(kRgbaz));
    EXPECT_NEAR(pixels.pixel(0, 0)[0], 0.613097, 1e-5);
    EXPECT_NEAR(pixels.pixel(0, 0)[1], 0.070194, 1e-5);
    EXPECT_NEAR(pixels.pixel(0, 0)[2], 0.020616, 1e-5);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(pixels.pixel(1, 0)[c], 1.0, 1e-5);
}

TEST(ColorTransform, GreyImagesConvertTheirOneChannel) {
    ImageInfo info;
    info.channels = {"Y", "A"};
    ImageBuffer pixel(filmcomp::Box2i(0, 0, 1, 1), 2);
    pixel.data()[0] = 0.5f;
    pixel.data()[1] = 0.5f;
    ColorTransform("sRGB", "linear").apply(pixel, ColorChannels::of(info));
    EXPECT_NEAR(pixel.data()[0], srgbToLinear(0.5), 1e-5);
    EXPECT_EQ(pixel.data()[1], 0.5f);
}

TEST(ColorTransform, ColourChannelsAreFoundByName) {
    ImageInfo info;
    info.channels = {"Z", "B", "G", "R"};
    ImageBuffer pixel(filmcomp::Box2i(0, 0, 1, 1), 4);
    const float before[4] = {0.5f, 0.2f, 0.4f, 0.6f};
    std::copy(before, before + 4, pixel.data());
    ColorTransform("sRGB", "linear").apply(pixel, ColorChannels::of(info));
    EXPECT_EQ(pixel.data()[0], 0.5f);
    for (int c = 1; c < 4; ++c) EXPECT_NEAR(pixel.data()[c], srgbToLinear(before[c]), 1e-5) << c;
}

// Data has no colour to convert: marking colour as data changes no value, and converting data to
// colour is refused rather than silently doing nothing (OCIO makes it a no-op).
TEST(ColorTransform, DataIsNeverConverted) {
    EXPECT_TRUE(ColorTransform("linear", "raw").isIdentity());
    EXPECT_TRUE(ColorTransform("raw", "raw").isIdentity());
    EXPECT_TRUE(ColorTransform("linear", "linear").isIdentity());
    EXPECT_FALSE(ColorTransform("linear", "sRGB").isIdentity());
    try {
        ColorTransform("raw", "sRGB");
        FAIL() << "data was converted to colour";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("'raw' is a data colour space"));
    }
}

// constant (R, G, B, A) -> ColorSpace, rendered with tiny tiles.
Engine colorSpaceGraph(const std::string& from, const std::string& to, RenderOptions options = {}) {
    GraphBuilder g;
    g.add("plate", "Constant",
          {{"color", Value(Value::List{0.5, 0.04, 2.0, 0.7})}, {"size", Value(Value::List{7, 5})}});
    g.add("convert", "ColorSpace", {{"in", "plate"}, {"from", from}, {"to", to}});
    options.tileSize = 3;
    return Engine(g.build(), options);
}

TEST(ColorSpaceNode, ConvertsColourAndKeepsAlpha) {
    Engine engine = colorSpaceGraph("sRGB", "linear");
    EXPECT_EQ(engine.info("convert").metadata.at("oiio:ColorSpace"), "linear");
    const ImageBuffer out = engine.render("convert");
    ASSERT_EQ(out.box(), filmcomp::Box2i(0, 0, 7, 5));
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) {
            const float* p = out.pixel(x, y);
            EXPECT_NEAR(p[0], srgbToLinear(0.5), 1e-5);
            EXPECT_NEAR(p[1], srgbToLinear(0.04), 1e-5);
            EXPECT_NEAR(p[2], srgbToLinear(2.0), 2e-5);
            EXPECT_EQ(p[3], 0.7f);
        }
    EXPECT_EQ(engine.stats().nodes.at("convert").skippedTiles, 0);
}

TEST(ColorSpaceNode, IdentityForwardsTiles) {
    Engine engine = colorSpaceGraph("linear", "linear");
    engine.render("convert");
    const filmcomp::NodeStats& stats = engine.stats().nodes.at("convert");
    EXPECT_EQ(stats.tiles, 3 * 2);
    EXPECT_EQ(stats.skippedTiles, stats.tiles);
}

TEST(ColorSpaceNode, UnknownColourSpaceListsTheKnownOnes) {
    try {
        colorSpaceGraph("linear", "Rec.2020");
        FAIL() << "an unknown colour space was accepted";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "convert");
        EXPECT_THAT(e.what(), HasSubstr("'to': unknown colour space 'Rec.2020'"));
        EXPECT_THAT(e.what(), HasSubstr("in the OpenColorIO config '" + filmcomp::nodes::ocioConfigPath() + "'"));
        EXPECT_THAT(e.what(), HasSubstr("known: linear, sRGB, Rec.709, ACEScg, ACES2065-1, raw"));
    }
}

// A config with one colour space the shipped config lacks, and without sRGB.
std::string writeTestConfig(const TempDir& dir) {
    const std::string path = dir.file("test.ocio");
    std::ofstream(path) << R"(ocio_profile_version: 2
roles:
  default: filmcomp_test_space
  scene_linear: filmcomp_test_space
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  test:
    - !<View> {name: Raw, colorspace: filmcomp_test_space}
colorspaces:
  - !<ColorSpace>
    name: filmcomp_test_space
    isdata: false
)";
    return path;
}

TEST(OcioConfig, EnvironmentValueSelectsTheConfig) {
    TempDir dir;
    const std::string path = writeTestConfig(dir);
    const auto custom = loadOcioConfig(path.c_str());
    EXPECT_TRUE(custom->getColorSpace("filmcomp_test_space"));
    EXPECT_FALSE(custom->getColorSpace("sRGB"));
    for (const char* unset : {static_cast<const char*>(nullptr), ""}) {
        const auto shipped = loadOcioConfig(unset);
        EXPECT_TRUE(shipped->getColorSpace("ACEScg"));
        EXPECT_FALSE(shipped->getColorSpace("filmcomp_test_space"));
    }
}

TEST(OcioConfig, UnloadableConfigIsAnError) {
    try {
        loadOcioConfig("/nonexistent/filmcomp.ocio");
        FAIL() << "a missing config loaded";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("'/nonexistent/filmcomp.ocio' named by $OCIO"));
    }
}

bool buildsWithColourSpace(const std::string& name) {
    GraphBuilder g;
    g.add("plate", "Constant", {{"size", Value(Value::List{2, 2})}});
    g.add("convert", "ColorSpace", {{"in", "plate"}, {"from", name}, {"to", name}});
    try {
        g.build();
        return true;
    } catch (const Error&) {
        return false;
    }
}

// The process loads its config once, so $OCIO is set in a fresh process (a death test in
// "threadsafe" style re-runs this test alone in a new process).
TEST(OcioConfig, NodesUseTheConfigNamedByOcio) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    TempDir dir;
    const std::string path = writeTestConfig(dir);
    EXPECT_EXIT(
        {
            ::setenv("OCIO", path.c_str(), 1);
            std::exit(buildsWithColourSpace("filmcomp_test_space") && !buildsWithColourSpace("sRGB") ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "");
    if (std::getenv("OCIO") == nullptr) {
        EXPECT_FALSE(buildsWithColourSpace("filmcomp_test_space"));
    }
}

}  // namespace
