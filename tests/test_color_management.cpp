// The colour policy on the shipped config: what is linear light, which roles `auto` uses, the
// colour space an image carries through Read, ColorSpace, Merge and OCIODisplay, and where the
// config is found. Expected pixels come from OpenColorIO's own processors on the same config.
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/color_transform.h"

#include <OpenImageIO/imageio.h>

#include <array>
#include <fstream>

namespace {

namespace fs = std::filesystem;
using filmcomp::Box2i;
using filmcomp::Engine;
using filmcomp::Error;
using filmcomp::GraphBuilder;
using filmcomp::ImageBuffer;
using filmcomp::Value;
using filmcomp::nodes::builtInConfigText;
using filmcomp::nodes::displayReferredColorSpace;
using filmcomp::nodes::fileColorSpace;
using filmcomp::nodes::FileColorSpace;
using filmcomp::nodes::findOcioConfig;
using filmcomp::nodes::isLinearColorSpace;
using filmcomp::nodes::kColorSpaceKey;
using filmcomp::nodes::knownChromaticities;
using filmcomp::nodes::ocioConfig;
using filmcomp::nodes::ocioConfigPath;
using filmcomp::nodes::shippedConfigCandidates;
using filmcomp::nodes::workingColorSpace;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;
using ::testing::HasSubstr;
namespace OCIO = OCIO_NAMESPACE;

using Rgb = std::array<float, 3>;

Rgb viaOcio(const OCIO::ConstTransformRcPtr& transform, Rgb rgb) {
    ocioConfig()->getProcessor(transform)->getDefaultCPUProcessor()->applyRGB(rgb.data());
    return rgb;
}

Rgb converted(const std::string& from, const std::string& to, Rgb rgb) {
    OCIO::ColorSpaceTransformRcPtr transform = OCIO::ColorSpaceTransform::Create();
    transform->setSrc(from.c_str());
    transform->setDst(to.c_str());
    return viaOcio(transform, rgb);
}

void expectPixel(const ImageBuffer& image, int x, int y, const Rgb& expected, float tolerance = 1e-6f) {
    const float* p = image.pixel(x, y);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], expected[size_t(c)], tolerance) << "channel " << c << " at " << x << "," << y;
}

TEST(ColorPolicy, LinearLightIsFoundByProbingTheConversion) {
    const OCIO::Config& config = *ocioConfig();
    for (const char* linear : {"linear", "ACEScg", "ACES2065-1", "scene_linear"})
        EXPECT_TRUE(isLinearColorSpace(config, linear)) << linear;
    for (const char* encoded : {"sRGB", "Rec.709", "raw"}) EXPECT_FALSE(isLinearColorSpace(config, encoded)) << encoded;
}

TEST(ColorPolicy, RolesOfTheShippedConfig) {
    EXPECT_EQ(workingColorSpace(*ocioConfig()), "linear");
    EXPECT_EQ(displayReferredColorSpace(*ocioConfig()), "sRGB");
}

TEST(ColorPolicy, ChromaticitiesOfPublishedGamuts) {
    const OCIO::Config& config = *ocioConfig();
    using Xy = std::array<float, 8>;
    EXPECT_EQ(knownChromaticities(config, "linear"), (Xy{0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}));
    EXPECT_EQ(knownChromaticities(config, "ACEScg"),
              (Xy{0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f}));
    EXPECT_EQ(knownChromaticities(config, "ACES2065-1"),
              (Xy{0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f}));
    // Encoded and data spaces have no primaries a float file could declare.
    EXPECT_FALSE(knownChromaticities(config, "sRGB"));
    EXPECT_FALSE(knownChromaticities(config, "raw"));
}

OIIO::ImageSpec specOf(OIIO::TypeDesc type, const std::string& oiioTag, const std::string& stored = "") {
    OIIO::ImageSpec spec(4, 4, 3, type);
    if (!oiioTag.empty()) spec.attribute(kColorSpaceKey, oiioTag);
    if (!stored.empty()) spec.attribute(filmcomp::nodes::kExrColorSpaceAttribute, stored);
    return spec;
}

std::string autoSpace(const OIIO::ImageSpec& spec, const std::string& path, const std::string& format) {
    return fileColorSpace(*ocioConfig(), spec, path, format).name;
}

TEST(ColorPolicy, AutoReadsWhatTheFileSays) {
    using OIIO::TypeDesc;
    // OIIO calls every EXR "Linear"; filmcomp's attribute is what the file itself says.
    EXPECT_EQ(autoSpace(specOf(TypeDesc::HALF, "Linear"), "a.exr", "openexr"), "linear");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::HALF, "Linear", "acescg"), "a.exr", "openexr"), "ACEScg");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::HALF, "Linear", "no such space"), "a.exr", "openexr"), "linear");
    // PNG: the stored text, OIIO's generic names, else the display-referred role.
    EXPECT_EQ(autoSpace(specOf(TypeDesc::UINT8, "Rec.709"), "a.png", "png"), "Rec.709");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::UINT16, "Linear"), "a.png", "png"), "linear");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::UINT8, "GammaCorrected1.8"), "a.png", "png"), "sRGB");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::UINT8, ""), "a.tif", "tiff"), "sRGB");
    EXPECT_EQ(autoSpace(specOf(TypeDesc::FLOAT, ""), "a.tif", "tiff"), "linear");
    const FileColorSpace why = fileColorSpace(*ocioConfig(), specOf(TypeDesc::UINT16, ""), "a.tif", "tiff");
    EXPECT_THAT(why.reason, HasSubstr("display-referred role"));
}

// Another program's EXR that names its primaries but no colour space.
TEST(ColorPolicy, AutoMatchesChromaticitiesToALinearSpace) {
    auto withPrimaries = [](std::array<float, 8> xy) {
        OIIO::ImageSpec spec = specOf(OIIO::TypeDesc::HALF, "Linear");
        spec.attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), xy.data());
        return fileColorSpace(*ocioConfig(), spec, "a.exr", "openexr");
    };
    const FileColorSpace ap1 = withPrimaries({0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f});
    EXPECT_EQ(ap1.name, "ACEScg");
    EXPECT_EQ(ap1.reason, "its chromaticities");
    EXPECT_EQ(withPrimaries({0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}).name, "linear");
    // P3-D65: no space of the shipped config has these primaries.
    const FileColorSpace p3 = withPrimaries({0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f});
    EXPECT_EQ(p3.name, "linear");
    EXPECT_THAT(p3.reason, HasSubstr("role scene_linear"));
}

// An image at a known place with R, G, B unequal, so matrices are exercised, and alpha.
const Rgb kColour = {0.25f, 0.5f, 0.125f};

std::string writePlate(const TempDir& dir, const std::string& name, const std::string& stored) {
    const std::string path = dir.file(name);
    OIIO::ImageSpec spec(3, 2, 4, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B", "A"};
    spec.alpha_channel = 3;
    if (!stored.empty()) spec.attribute(filmcomp::nodes::kExrColorSpaceAttribute, stored);
    std::vector<float> pixels;
    for (int i = 0; i < 6; ++i) pixels.insert(pixels.end(), {kColour[0], kColour[1], kColour[2], 1.0f});
    std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
    EXPECT_TRUE(out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()) && out->close());
    return path;
}

TEST(ColorPolicy, ReadKeepsALinearSpaceAndSaysSo) {
    TempDir dir;
    GraphBuilder g;
    g.add("plate", "Read", {{"file", writePlate(dir, "cg.exr", "ACEScg")}});
    g.add("linear", "ColorSpace", {{"in", "plate"}, {"to", "linear"}});
    Engine engine(g.build());
    EXPECT_EQ(engine.info("plate").metadata.at(kColorSpaceKey), "ACEScg");
    expectPixel(engine.render("plate"), 2, 1, kColour, 0);
    // ColorSpace without from: converts from the space the image carries.
    EXPECT_EQ(engine.info("linear").metadata.at(kColorSpaceKey), "linear");
    expectPixel(engine.render("linear"), 2, 1, converted("ACEScg", "linear", kColour));
}

TEST(ColorPolicy, ReadDecodesAnEncodedSpace) {
    TempDir dir;
    GraphBuilder g;
    g.add("plate", "Read", {{"file", writePlate(dir, "video.exr", "")}, {"colorspace", "Rec.709"}});
    Engine engine(g.build());
    EXPECT_EQ(engine.info("plate").metadata.at(kColorSpaceKey), "linear");
    expectPixel(engine.render("plate"), 0, 0, converted("Rec.709", "linear", kColour));
}

// Constant (working space) over B, where B is `b`'s colour space.
Engine mergeOver(const std::string& bSpace) {
    GraphBuilder g;
    g.add("a", "Constant", {{"color", Value(Value::List{0.1, 0.2, 0.3, 0.5})}, {"size", Value(Value::List{4, 4})}});
    g.add("plate", "Constant", {{"color", Value(Value::List{kColour[0], kColour[1], kColour[2], 1.0})},
                                {"size", Value(Value::List{4, 4})}});
    g.add("b", "ColorSpace", {{"in", "plate"}, {"from", "linear"}, {"to", bSpace}});
    g.add("comp", "Merge", {{"in", "a"}, {"b", "b"}});
    return Engine(g.build());
}

TEST(ColorPolicy, MergeBringsBIntoTheColourSpaceOfA) {
    Engine engine = mergeOver("ACEScg");
    EXPECT_EQ(engine.info("comp").metadata.at(kColorSpaceKey), "linear");
    // B converted back is the plate (to float rounding); over with A at alpha 0.5.
    const Rgb b = converted("ACEScg", "linear", converted("linear", "ACEScg", kColour));
    expectPixel(engine.render("comp"), 1, 1, {0.1f + 0.5f * b[0], 0.2f + 0.5f * b[1], 0.3f + 0.5f * b[2]});
}

TEST(ColorPolicy, MergeOfDataAndColourIsAnError) {
    try {
        mergeOver("raw").info("comp");
        FAIL() << "data was merged with colour";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "comp");
        EXPECT_THAT(e.what(), HasSubstr("A is in colour space 'linear' and B in 'raw'"));
    }
}

TEST(ColorPolicy, DataIsConvertedOnlyWhenFromSaysWhatItIs) {
    auto graph = [](Value::Map convert) {
        GraphBuilder g;
        g.add("plate", "Constant", {{"color", Value(Value::List{kColour[0], kColour[1], kColour[2], 1.0})},
                                    {"size", Value(Value::List{2, 2})}});
        g.add("matte", "ColorSpace", {{"in", "plate"}, {"to", "raw"}});
        convert.emplace_back("in", Value("matte"));
        g.add("convert", "ColorSpace", convert);
        return Engine(g.build());
    };
    try {
        graph({{"to", "sRGB"}}).info("convert");
        FAIL() << "data was converted";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "convert");
        EXPECT_THAT(e.what(), HasSubstr("'raw' is a data colour space"));
        EXPECT_THAT(e.what(), HasSubstr("from:"));
    }
    Engine engine = graph({{"from", "linear"}, {"to", "sRGB"}});
    expectPixel(engine.render("convert"), 0, 0, converted("linear", "sRGB", kColour));
}

TEST(ColorPolicy, OcioDisplayAppliesTheConfigsViewAndTagsItsSpace) {
    GraphBuilder g;
    g.add("plate", "Constant", {{"color", Value(Value::List{kColour[0], kColour[1], kColour[2], 1.0})},
                                {"size", Value(Value::List{2, 2})}});
    g.add("show", "OCIODisplay", {{"in", "plate"}, {"display", "sRGB"}, {"view", "Standard"}});
    Engine engine(g.build());
    OCIO::DisplayViewTransformRcPtr view = OCIO::DisplayViewTransform::Create();
    view->setSrc("linear");
    view->setDisplay("sRGB");
    view->setView("Standard");
    expectPixel(engine.render("show"), 1, 1, viaOcio(view, kColour));
    EXPECT_EQ(engine.info("show").metadata.at(kColorSpaceKey), "sRGB");
}

std::string buildError(const Value::Map& display) {
    GraphBuilder g;
    g.add("plate", "Constant", {{"size", Value(Value::List{2, 2})}});
    Value::Map params = display;
    params.emplace_back("in", Value("plate"));
    g.add("show", "OCIODisplay", params);
    try {
        g.build();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(ColorPolicy, UnknownDisplayOrViewListsTheKnownOnes) {
    EXPECT_THAT(buildError({{"display", "P3"}}), HasSubstr("unknown display 'P3' in the OpenColorIO config '"));
    EXPECT_THAT(buildError({{"display", "P3"}}), HasSubstr("(known: sRGB)"));
    EXPECT_THAT(buildError({{"view", "Filmic"}}), HasSubstr("'view': unknown view 'Filmic' of display 'sRGB'"));
    EXPECT_THAT(buildError({{"view", "Filmic"}}), HasSubstr("(known: Standard, Raw)"));
    EXPECT_EQ(buildError({}), "");
}

// The copy compiled in is the shipped file, byte for byte, and loads as a config.
TEST(OcioConfigSearch, BuiltInCopyIsTheShippedConfig) {
    std::ifstream file(std::string(FILMCOMP_SOURCE_DIR) + "/nodes/ocio/config.ocio", std::ios::binary);
    const std::string shipped((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    EXPECT_EQ(std::string(builtInConfigText()), shipped);
    std::istringstream text(builtInConfigText());
    EXPECT_NO_THROW(OCIO::Config::CreateFromStream(text)->validate());
}

// The test program sits in build/bin like the CLI, so the shipped config is build/share's copy.
TEST(OcioConfigSearch, ShippedConfigIsBesideTheProgram) {
    const std::vector<std::string> candidates = shippedConfigCandidates();
    ASSERT_FALSE(candidates.empty());
    const fs::path program = fs::read_symlink("/proc/self/exe");
    EXPECT_EQ(candidates.front(), (program.parent_path().parent_path() / "share/filmcomp/ocio/config.ocio").string());
    EXPECT_EQ(findOcioConfig(nullptr).path, candidates.front());
    EXPECT_FALSE(findOcioConfig("").fromEnvironment);
    EXPECT_TRUE(findOcioConfig("/some/config.ocio").fromEnvironment);
    if (std::getenv("OCIO") == nullptr) {
        EXPECT_EQ(ocioConfigPath(), candidates.front());
    }
}

using filmcomp::testing::sameBits;

// Renders Read(`in`) -> Write(`out`, params) in-process.
void readAndWrite(const std::string& in, const std::string& out, Value::Map writeParams = {}) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", in}});
    writeParams.emplace_back("in", Value("plate"));
    writeParams.emplace_back("file", Value(out));
    g.add("out", "Write", writeParams);
    Engine(g.build()).renderOutputs();
}

ImageBuffer readBack(const std::string& path) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", path}, {"colorspace", "raw"}});  // the stored values
    return Engine(g.build()).render("plate");
}

// A file in an encoding other than the display-referred one comes back in that encoding.
TEST(ColorRoundTrip, AnEncodedFileIsWrittenBackInItsEncoding) {
    TempDir dir;
    readAndWrite(writePlate(dir, "plate.exr", ""), dir.file("video.png"), {{"colorspace", "Rec.709"}});
    readAndWrite(dir.file("video.png"), dir.file("again.png"));
    EXPECT_TRUE(sameBits(readBack(dir.file("video.png")), readBack(dir.file("again.png"))));
    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("again.png")}});
    EXPECT_EQ(Engine(g.build()).info("plate").metadata.at("read.colorspace"), "Rec.709");
}

// TIFF and HDR cannot name ACEScg: auto writes scene_linear, which is what reading them assumes.
TEST(ColorRoundTrip, FloatFilesThatCannotNameTheirSpaceHoldSceneLinear) {
    TempDir dir;
    const std::string cg = writePlate(dir, "cg.exr", "ACEScg");
    const Rgb expected = converted("ACEScg", "linear", kColour);
    for (const char* name : {"cg.tif", "cg.hdr"}) {
        readAndWrite(cg, dir.file(name), name == std::string("cg.tif") ? Value::Map{{"bits", "float"}} : Value::Map{});
        expectPixel(readBack(dir.file(name)), 1, 1, expected, name == std::string("cg.hdr") ? 0.01f : 1e-6f);
    }
}

// Write checks what it will write when the graph is described, so `validate` sees it too.
TEST(ColorRoundTrip, WriteProblemsShowBeforeRendering) {
    GraphBuilder g;
    g.add("plate", "Constant", {{"size", Value(Value::List{2, 2})}});
    g.add("rg", "Shuffle", {{"in", "plate"}, {"channels", Value::map({{"R", Value("R")}, {"G", Value("G")}})}});
    g.add("out", "Write", {{"in", "rg"}, {"file", "/nonexistent/rg.jpg"}});
    Engine engine(g.build());
    try {
        engine.info("out");
        FAIL() << "R and G alone went to a JPEG";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "out");
    }
}

}  // namespace
