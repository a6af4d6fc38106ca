// Write's colour spaces, channels and file formats (DPX, HDR beside EXR, TIFF, PNG, JPEG). Every
// file is read back with OpenImageIO, and colour is compared with OpenColorIO's own processors on
// the config the process uses, never with numbers that came from filmcomp.
#include "tests/cli_harness.h"
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/color_management.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>

namespace {

namespace fs = std::filesystem;
namespace OCIO = OCIO_NAMESPACE;
using filmcomp::Engine;
using filmcomp::Error;
using filmcomp::GraphBuilder;
using filmcomp::Value;
using filmcomp::testing::TempDir;
using ::testing::HasSubstr;

using Rgb = std::array<float, 3>;

// Linear colours from the toe to over-range and negative, R, G, B unequal so a mix-up shows.
const std::vector<Rgb> kColours = {{0.0f, 0.001f, 0.01f}, {0.05f, 0.18f, 0.5f}, {0.9f, 1.0f, 0.3f},
                                   {2.0f, -0.1f, 0.7f},   {0.02f, 0.6f, 0.95f}, {0.35f, 0.004f, 0.75f}};

float alphaAt(int x) { return 1.0f - 0.125f * float(x); }
float depthAt(int x) { return 10.0f + float(x); }

// kColours as one row of a float EXR with `channels` among R, G, B, A, Z (any other name gets
// R's value): what Read gives the graph, in the colour space Read is told.
void writeColours(const std::string& path, const std::vector<std::string>& channels = {"R", "G", "B", "A", "Z"}) {
    filmcomp::testing::writeExr(path, int(kColours.size()), 1, channels, [&](int x, int, int c) {
        const std::string& name = channels[size_t(c)];
        if (name == "A") return alphaAt(x);
        if (name == "Z") return depthAt(x);
        return kColours[size_t(x)][name == "G" ? 1 : name == "B" ? 2 : 0];
    });
}

// Read `source` -> Write `target`, rendered.
void readAndWrite(const std::string& source, const std::string& target, Value::Map writeParams = {},
                  Value::Map readParams = {}) {
    GraphBuilder g;
    readParams.insert(readParams.begin(), {"file", source});
    g.add("plate", "Read", readParams);
    writeParams.insert(writeParams.begin(), {{"in", "plate"}, {"file", target}});
    g.add("out", "Write", writeParams);
    Engine(g.build()).renderOutputs();
}

// readAndWrite's error (building the graph or rendering), or "" when it worked.
std::string writeError(const std::string& source, const std::string& target, Value::Map writeParams = {},
                       Value::Map readParams = {}) {
    try {
        readAndWrite(source, target, std::move(writeParams), std::move(readParams));
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// A file as OIIO reads it: float values (integer codes divided by their top code), colour as
// stored, not premultiplied.
struct Stored {
    OIIO::ImageSpec spec;
    std::vector<float> values;

    float at(int x, int c) const { return values[size_t(x) * size_t(spec.nchannels) + size_t(c)]; }
    // The code a value of a `bits`-bit file stands for.
    float code(int x, int c, int bits) const { return std::round(at(x, c) * float((1 << bits) - 1)); }
    std::string attribute(const std::string& name) const { return spec.get_string_attribute(name); }
};

Stored stored(const std::string& path) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    Stored file{in->spec(), {}};
    file.values.resize(file.spec.image_pixels() * size_t(file.spec.nchannels));
    EXPECT_TRUE(in->read_image(0, 0, 0, file.spec.nchannels, OIIO::TypeDesc::FLOAT, file.values.data()))
        << in->geterror();
    return file;
}

// The config of this process, loaded anew: a reference independent of filmcomp's processors.
const OCIO::ConstConfigRcPtr& reference() {
    static const OCIO::ConstConfigRcPtr config =
        OCIO::Config::CreateFromFile(filmcomp::nodes::ocioConfigPath().c_str());
    return config;
}

std::vector<Rgb> applied(const OCIO::ConstProcessorRcPtr& processor, std::vector<Rgb> colours) {
    const OCIO::ConstCPUProcessorRcPtr cpu = processor->getDefaultCPUProcessor();
    for (Rgb& rgb : colours) cpu->applyRGB(rgb.data());
    return colours;
}

std::vector<Rgb> converted(const std::string& from, const std::string& to) {
    return applied(reference()->getProcessor(from.c_str(), to.c_str()), kColours);
}

std::vector<Rgb> throughDisplay(const std::string& from, const std::string& display, const std::string& view) {
    OCIO::DisplayViewTransformRcPtr transform = OCIO::DisplayViewTransform::Create();
    transform->setSrc(from.c_str());
    transform->setDisplay(display.c_str());
    transform->setView(view.c_str());
    return applied(reference()->getProcessor(transform), kColours);
}

// Each colour channel of `file`, a `bits`-bit file, holds the code nearest to `expected`.
void expectNearestCodes(const Stored& file, const std::vector<Rgb>& expected, int bits, const std::string& what) {
    ASSERT_EQ(file.spec.width, int(expected.size())) << what;
    const double top = double((1 << bits) - 1);
    for (int x = 0; x < file.spec.width; ++x)
        for (int c = 0; c < 3; ++c) {
            const double ideal = std::clamp(double(expected[size_t(x)][size_t(c)]), 0.0, 1.0) * top;
            // Half a code, and a hair for the float rounding of two processors.
            EXPECT_LE(std::fabs(file.code(x, c, bits) - ideal), 0.5 + 1e-3) << what << " pixel " << x << ", channel " << c;
        }
}

// Each colour channel of float `file` is `expected` to float precision.
void expectFloats(const Stored& file, const std::vector<Rgb>& expected, const std::string& what) {
    ASSERT_EQ(file.spec.width, int(expected.size())) << what;
    for (int x = 0; x < file.spec.width; ++x)
        for (int c = 0; c < 3; ++c) {
            const float e = expected[size_t(x)][size_t(c)];
            EXPECT_NEAR(file.at(x, c), e, 2e-6f * std::max(1.0f, std::fabs(e))) << what << " pixel " << x << ", channel " << c;
        }
}

// `file` holds the channels `names`. EXR keeps names, in an order of its own; TIFF keeps
// positions only, so there just their number is compared.
void expectChannels(const Stored& file, std::vector<std::string> names, const std::string& what) {
    std::vector<std::string> held = file.spec.channelnames;
    const std::string extension = fs::path(what).extension().string();
    if (extension == ".tif") {
        EXPECT_EQ(held.size(), names.size()) << what;
        return;
    }
    if (extension == ".exr") {
        std::sort(held.begin(), held.end());
        std::sort(names.begin(), names.end());
    }
    EXPECT_EQ(held, names) << what;
}

const std::array<float, 8> kAp1 = {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f};
const std::array<float, 8> kRec709 = {0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f};

void expectChromaticities(const Stored& file, const std::array<float, 8>& expected, const std::string& what) {
    const OIIO::ParamValue* found = file.spec.find_attribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8));
    ASSERT_TRUE(found) << what << " has no chromaticities";
    const float* xy = static_cast<const float*>(found->data());
    for (size_t i = 0; i < expected.size(); ++i) EXPECT_FLOAT_EQ(xy[i], expected[i]) << what << " value " << i;
}

// ---- Colour spaces ---------------------------------------------------------------------------

TEST(WriteColour, ExrAutoKeepsTheImagesColourSpaceAndNamesIt) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    readAndWrite(dir.file("colours.exr"), dir.file("aces.exr"), {}, {{"colorspace", "ACEScg"}});
    readAndWrite(dir.file("colours.exr"), dir.file("linear.exr"));

    const Stored aces = stored(dir.file("aces.exr"));
    expectFloats(aces, kColours, "ACEScg EXR");
    EXPECT_EQ(aces.attribute(filmcomp::nodes::kExrColorSpaceAttribute), "ACEScg");
    expectChromaticities(aces, kAp1, "ACEScg EXR");
    const Stored linear = stored(dir.file("linear.exr"));
    EXPECT_EQ(linear.attribute(filmcomp::nodes::kExrColorSpaceAttribute), "linear");
    expectChromaticities(linear, kRec709, "linear EXR");
}

TEST(WriteColour, IntegerFilesEncodeLinearLightToTheDisplayReferredSpace) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    const std::vector<Rgb> srgb = converted("linear", "sRGB");
    for (int bits : {8, 16}) {
        const std::string png = dir.file("out" + std::to_string(bits) + ".png");
        readAndWrite(dir.file("colours.exr"), png, {{"bits", bits}});
        const Stored file = stored(png);
        EXPECT_EQ(file.attribute("oiio:ColorSpace"), "sRGB") << bits;
        expectNearestCodes(file, srgb, bits, std::to_string(bits) + "-bit PNG");
    }
    // So is an 8-bit TIFF: float or integer decides, not the format.
    readAndWrite(dir.file("colours.exr"), dir.file("out.tif"), {{"bits", 8}});
    expectNearestCodes(stored(dir.file("out.tif")), srgb, 8, "8-bit TIFF");
}

TEST(WriteColour, AnExplicitColourSpaceConverts) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    readAndWrite(dir.file("colours.exr"), dir.file("aces.exr"), {{"colorspace", "ACEScg"}});
    readAndWrite(dir.file("colours.exr"), dir.file("rec709.png"), {{"colorspace", "rec.709"}});

    const Stored aces = stored(dir.file("aces.exr"));
    expectFloats(aces, converted("linear", "ACEScg"), "EXR");
    EXPECT_EQ(aces.attribute(filmcomp::nodes::kExrColorSpaceAttribute), "ACEScg");
    const Stored rec709 = stored(dir.file("rec709.png"));
    expectNearestCodes(rec709, converted("linear", "Rec.709"), 8, "PNG");
    EXPECT_EQ(rec709.attribute("oiio:ColorSpace"), "Rec.709");  // the config's spelling
}

TEST(WriteColour, DisplayAndViewApplyTheViewTransform) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    // A float file, which auto would keep linear: only the view transform encodes it.
    readAndWrite(dir.file("colours.exr"), dir.file("standard.exr"), {{"display", "sRGB"}, {"view", "Standard"}});
    const Stored standard = stored(dir.file("standard.exr"));
    expectFloats(standard, throughDisplay("linear", "sRGB", "Standard"), "sRGB/Standard");
    EXPECT_EQ(standard.attribute(filmcomp::nodes::kExrColorSpaceAttribute), "sRGB");

    // A view alone is a view of the default display.
    readAndWrite(dir.file("colours.exr"), dir.file("raw.exr"), {{"view", "Raw"}});
    const Stored raw = stored(dir.file("raw.exr"));
    expectFloats(raw, throughDisplay("linear", reference()->getDefaultDisplay(), "Raw"), "default display, Raw");
    EXPECT_EQ(raw.attribute(filmcomp::nodes::kExrColorSpaceAttribute), "raw");
}

TEST(WriteColour, DataIsWrittenUnchanged) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    readAndWrite(dir.file("colours.exr"), dir.file("data.png"), {}, {{"colorspace", "raw"}});
    const Stored file = stored(dir.file("data.png"));
    EXPECT_EQ(file.attribute("oiio:ColorSpace"), "raw");
    expectNearestCodes(file, kColours, 8, "data PNG");
}

// A scene in `dir` reading colours.exr into `write`, a Write node's flow map; rendered by the CLI.
filmcomp::testing::CliResult renderScene(const TempDir& dir, const std::string& readParams, const std::string& write) {
    writeColours(dir.file("colours.exr"));
    filmcomp::testing::writeBytes(dir.path() / "scene.yaml",
                                  "filmcomp: 1\nnodes:\n  - {id: plate, type: Read, file: colours.exr" + readParams +
                                      "}\n  - " + write + "\n");
    return filmcomp::testing::runCli(dir.path(), "render scene.yaml");
}

// "scene.yaml:4:COLUMN: " where COLUMN is that of `value` in `write` (line 4 of renderScene's).
std::string positionOf(const std::string& write, const std::string& value) {
    return "scene.yaml:4:" + std::to_string(write.find(value) + 5) + ": node 'out': ";
}

TEST(WriteColour, DataToAColourSpaceIsAnErrorAtTheParameter) {
    TempDir dir;
    const std::string write = "{id: out, type: Write, in: plate, file: out.png, colorspace: sRGB}";
    const filmcomp::testing::CliResult r = renderScene(dir, ", colorspace: raw", write);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr(positionOf(write, "sRGB")));
    EXPECT_THAT(r.out, HasSubstr("ColorSpace node with an explicit from:"));
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
}

TEST(WriteColour, ColourSpaceAndDisplayNamesAreCheckedWhenTheGraphIsBuilt) {
    // The scene's error for a Write with `params`, which must point at the value `at`.
    auto expectError = [](const std::string& params, const std::string& at, const std::string& message) {
        const std::string write = "  - {id: out, type: Write, in: c, file: out.png, " + params + "}";
        const std::string position = "test.yaml:4:" + std::to_string(write.find(at) + 1) + ": node 'out': ";
        EXPECT_THAT(filmcomp::testing::loadError("filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n" + write + "\n"),
                    HasSubstr(position + message));
    };
    EXPECT_EQ(filmcomp::testing::loadError("filmcomp: 1\nnodes:\n  - {id: c, type: Constant}\n"
                                           "  - {id: out, type: Write, in: c, file: out.png, display: srgb, view: standard}\n"),
              "");  // case does not matter
    expectError("colorspace: sRGB, display: sRGB", "sRGB", "'colorspace': colorspace and display/view both choose");
    expectError("display: Cinema", "Cinema", "'display': unknown display 'Cinema'");
    expectError("display: sRGB, view: Film", "Film", "'view': unknown view 'Film' of display 'sRGB'");
    expectError("colorspace: P3", "P3", "'colorspace': unknown colour space 'P3'");
}

// ---- Channels --------------------------------------------------------------------------------

TEST(WriteChannels, DefaultsFollowTheFormat) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    using Names = std::vector<std::string>;
    const Names rgb = {"R", "G", "B"}, all = {"R", "G", "B", "A", "Z"};
    const std::vector<std::tuple<std::string, Value::Map, Names>> cases = {
        {"out.exr", {}, all},          {"float.tif", {{"bits", "float"}}, all}, {"out.tif", {}, rgb},
        {"out.png", {}, rgb},          {"out.jpg", {}, rgb},                    {"out.dpx", {}, rgb},
        {"out.hdr", {}, rgb},
    };
    for (const auto& [name, params, names] : cases) {
        readAndWrite(dir.file("colours.exr"), dir.file(name), params);
        expectChannels(stored(dir.file(name)), names, name);
    }
}

TEST(WriteChannels, PresetsAndListsChooseTheChannels) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    using Names = std::vector<std::string>;
    const std::vector<std::tuple<std::string, Value, Names>> cases = {
        {"rgb.exr", "rgb", {"R", "G", "B"}},
        {"rgba.exr", "rgba", {"R", "G", "B", "A"}},
        {"all.tif", "all", {"R", "G", "B", "A", "Z"}},
        {"rgba.png", "rgba", {"R", "G", "B", "A"}},
        {"rgba.dpx", "rgba", {"R", "G", "B", "A"}},
        {"listed.exr", Value(Value::List{"Z", "A", "G"}), {"Z", "A", "G"}},
        {"listed.tif", Value(Value::List{"Z", "G"}), {"Z", "G"}},
    };
    for (const auto& [name, channels, names] : cases) {
        readAndWrite(dir.file("colours.exr"), dir.file(name), {{"channels", channels}, {"colorspace", "linear"}});
        expectChannels(stored(dir.file(name)), names, name);
    }
    // Listed channels hold the image's channels of those names (a TIFF, which has no names, in
    // the order listed).
    const Stored exr = stored(dir.file("listed.exr")), tif = stored(dir.file("listed.tif"));
    auto channel = [](const Stored& file, const std::string& name) {
        return int(std::find(file.spec.channelnames.begin(), file.spec.channelnames.end(), name) -
                   file.spec.channelnames.begin());
    };
    for (int x = 0; x < exr.spec.width; ++x) {
        EXPECT_EQ(exr.at(x, channel(exr, "Z")), depthAt(x));
        EXPECT_EQ(exr.at(x, channel(exr, "A")), alphaAt(x));
        EXPECT_EQ(exr.at(x, channel(exr, "G")), kColours[size_t(x)][1]);
        EXPECT_NEAR(tif.at(x, 0), std::clamp(depthAt(x), 0.0f, 1.0f), 1e-9);
        EXPECT_NEAR(tif.at(x, 1), std::clamp(kColours[size_t(x)][1], 0.0f, 1.0f), 0.5 / 65535);
    }
    // One grey channel is the colour of rgb.
    writeColours(dir.file("grey.exr"), {"Y", "A"});
    readAndWrite(dir.file("grey.exr"), dir.file("grey.png"));
    readAndWrite(dir.file("grey.exr"), dir.file("greyalpha.png"), {{"channels", "rgba"}});
    EXPECT_EQ(stored(dir.file("grey.png")).spec.nchannels, 1);
    EXPECT_EQ(stored(dir.file("greyalpha.png")).spec.nchannels, 2);
}

TEST(WriteChannels, MissingOrUnholdableChannelsAreErrors) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    writeColours(dir.file("opaque.exr"), {"R", "G", "B"});
    writeColours(dir.file("grey.exr"), {"Y", "A"});
    auto error = [&](const std::string& source, const std::string& target, const Value& channels) {
        return writeError(dir.file(source), dir.file(target), {{"channels", channels}});
    };
    EXPECT_THAT(error("opaque.exr", "out.exr", "rgba"), HasSubstr("no alpha channel A (it has R, G, B); use channels: rgb"));
    EXPECT_THAT(error("colours.exr", "out.exr", Value(Value::List{"R", "Q"})), HasSubstr("the image has no channel 'Q'"));
    EXPECT_THAT(error("colours.exr", "out.png", "all"), HasSubstr("PNG files hold RGB, RGBA, Y, YA (Y = one grey channel)"));
    EXPECT_THAT(error("colours.exr", "out.png", "all"), HasSubstr("not R, G, B, A, Z (channels: all)"));
    EXPECT_THAT(error("colours.exr", "out.jpg", "rgba"), HasSubstr("JPEG files hold RGB, Y"));
    EXPECT_THAT(error("colours.exr", "out.png", Value(Value::List{"G", "R", "B"})), HasSubstr("not G, R, B"));
    EXPECT_THAT(error("grey.exr", "out.hdr", "rgb"), HasSubstr("HDR files hold RGB, not Y (channels: rgb)"));
    EXPECT_THAT(error("grey.exr", "out.dpx", "rgba"), HasSubstr("DPX files hold RGB, RGBA, Y"));
    for (const Value& bad : {Value("rgbz"), Value(Value::List{}), Value(Value::List{"R", "R"})})
        EXPECT_THAT(error("colours.exr", "out.exr", bad), HasSubstr("'channels'")) << bad.canonical();
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().extension(), ".exr") << entry.path() << " was written";
}

TEST(WriteChannels, AMissingChannelFailsTheRenderAtTheParameter) {
    TempDir dir;
    const std::string write = "{id: out, type: Write, in: plate, file: out.png, channels: [R, G, B, A, S]}";
    const filmcomp::testing::CliResult r = renderScene(dir, "", write);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_THAT(r.out, HasSubstr(positionOf(write, "[R") + "the image has no channel 'S'"));
    EXPECT_FALSE(fs::exists(dir.file("out.png")));
}

// ---- DPX and HDR -----------------------------------------------------------------------------

TEST(WriteFormats, DpxHoldsEachBitDepthToTheNearestCode) {
    TempDir dir;
    for (int bits : {8, 10, 12, 16}) {
        // Values a third and two thirds between codes, over the whole range: a writer that
        // truncates instead of rounding gets the upper ones a code low.
        const int top = (1 << bits) - 1;
        const int n = 48;
        const std::string source = dir.file("codes" + std::to_string(bits) + ".exr");
        auto value = [&](int x, int c) { return (float(x * top / n + c) + (x % 2 ? 0.3f : 0.7f)) / float(top); };
        filmcomp::testing::writeExr(source, n, 1, {"R", "G", "B"}, [&](int x, int, int c) { return value(x, c); });
        const std::string target = dir.file("out" + std::to_string(bits) + ".dpx");
        // linear: codes straight from the values.
        readAndWrite(source, target, {{"bits", bits}, {"colorspace", "linear"}});

        const Stored file = stored(target);
        EXPECT_EQ(file.spec.get_int_attribute("oiio:BitsPerSample"), bits);
        EXPECT_EQ(file.attribute("dpx:Transfer"), "Linear");
        for (int x = 0; x < n; ++x)
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(file.code(x, c, bits), std::round(double(value(x, c)) * top))
                    << bits << " bits, pixel " << x << ", channel " << c;
    }
}

TEST(WriteFormats, DpxIsTenBitDisplayReferredByDefault) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    readAndWrite(dir.file("colours.exr"), dir.file("out.dpx"));
    const Stored file = stored(dir.file("out.dpx"));
    EXPECT_EQ(file.spec.get_int_attribute("oiio:BitsPerSample"), 10);
    EXPECT_NE(file.attribute("dpx:Transfer"), "Linear");
    expectNearestCodes(file, converted("linear", "sRGB"), 10, "10-bit DPX");
}

TEST(WriteFormats, HdrHoldsLinearRgbWithinRgbePrecision) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    readAndWrite(dir.file("colours.exr"), dir.file("out.hdr"));
    const Stored file = stored(dir.file("out.hdr"));
    ASSERT_EQ(file.spec.nchannels, 3);
    ASSERT_EQ(file.spec.width, int(kColours.size()));
    for (int x = 0; x < file.spec.width; ++x) {
        // RGBE: 8 bits of mantissa under the exponent of the pixel's largest channel; no negatives.
        const Rgb& rgb = kColours[size_t(x)];
        const float largest = *std::max_element(rgb.begin(), rgb.end());
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(file.at(x, c), std::max(rgb[size_t(c)], 0.0f), largest / 128) << "pixel " << x << ", channel " << c;
    }

    // What RGBE cannot hold: infinity and floats from 2^127 up become its largest value, NaN 0,
    // and the pixel's other channels are kept.
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> extremes = {inf, 1, 0, 3e38f, nan, 0.5f};
    filmcomp::testing::writeExr(dir.file("extremes.exr"), 2, 1, {"R", "G", "B"},
                                [&](int x, int, int c) { return extremes[size_t(3 * x + c)]; });
    readAndWrite(dir.file("extremes.exr"), dir.file("extremes.hdr"));
    const Stored held = stored(dir.file("extremes.hdr"));
    const float top = std::ldexp(1.0f, 127);
    EXPECT_NEAR(held.at(0, 0), top, top / 128);
    EXPECT_NEAR(held.at(1, 0), top, top / 128);
    EXPECT_EQ(held.at(1, 1), 0.0f);
}

TEST(WriteFormats, DpxAndHdrHoldTheDisplayWindow) {
    TempDir dir;
    // Grey 0.5 over (2, 1)-(6, 4) of an 8 x 6 frame.
    OIIO::ImageSpec spec(4, 3, 3, OIIO::TypeDesc::FLOAT);
    spec.x = 2;
    spec.y = 1;
    spec.full_width = 8;
    spec.full_height = 6;
    const std::vector<float> grey(4 * 3 * 3, 0.5f);
    auto out = OIIO::ImageOutput::create(dir.file("window.exr"));
    ASSERT_TRUE(out && out->open(dir.file("window.exr"), spec) && out->write_image(OIIO::TypeDesc::FLOAT, grey.data()) &&
                out->close());
    for (const char* name : {"out.dpx", "out.hdr"}) {
        readAndWrite(dir.file("window.exr"), dir.file(name), {{"colorspace", "linear"}});
        const Stored file = stored(dir.file(name));
        EXPECT_EQ(std::vector<int>({file.spec.x, file.spec.y, file.spec.width, file.spec.height}),
                  std::vector<int>({0, 0, 8, 6})) << name;
        int lit = 0;
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 8; ++x) {
                const bool inside = x >= 2 && x < 6 && y >= 1 && y < 4;
                EXPECT_NEAR(file.values[size_t(y * 8 + x) * 3], inside ? 0.5f : 0.0f, 1e-3) << name << " " << x << "," << y;
                lit += inside;
            }
        EXPECT_EQ(lit, 12);
    }
}

TEST(WriteFormats, BitsAndExtensionsAreCheckedWhenTheGraphIsBuilt) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    auto error = [&](const std::string& target, const Value& bits) {
        return writeError(dir.file("colours.exr"), dir.file(target), {{"bits", bits}});
    };
    EXPECT_THAT(error("out.png", 10), HasSubstr("'bits': PNG files hold bits 8, 16, not 10"));
    EXPECT_THAT(error("out.tif", 12), HasSubstr("'bits': TIFF files hold bits 16, 8, float, not 12"));
    EXPECT_THAT(error("out.dpx", "half"), HasSubstr("'bits': DPX files hold bits 10, 8, 12, 16, not half"));
    EXPECT_THAT(error("out.hdr", 16), HasSubstr("'bits': HDR files hold bits float, not 16"));
    EXPECT_THAT(writeError(dir.file("colours.exr"), dir.file("out.cin")),
                HasSubstr("(supported: .exr, .tif, .tiff, .png, .jpg, .jpeg, .dpx, .hdr)"));
}

// ---- Round trips -----------------------------------------------------------------------------

TEST(WriteFormats, ReadingAndWritingAgainChangesNoPixel) {
    TempDir dir;
    writeColours(dir.file("colours.exr"));
    struct Case {
        std::string name;
        Value::Map write;
        Value::Map read;  // of the first write, which makes the file filmcomp wrote
    };
    const std::vector<Case> cases = {
        {"float.exr", {}, {{"colorspace", "ACEScg"}}},
        {"half.exr", {{"bits", "half"}}, {}},
        {"8.png", {}, {}},
        {"8a.png", {{"channels", "rgba"}}, {}},
        {"16.png", {{"bits", 16}}, {}},
        {"16.tif", {}, {}},
    };
    for (const Case& c : cases) {
        const std::string first = dir.file("first" + c.name), second = dir.file("second" + c.name);
        readAndWrite(dir.file("colours.exr"), first, c.write, c.read);
        readAndWrite(first, second, c.write);
        const Stored a = stored(first), b = stored(second);
        EXPECT_EQ(a.spec.channelnames, b.spec.channelnames) << c.name;
        EXPECT_EQ(a.values, b.values) << c.name;
        EXPECT_EQ(a.attribute("oiio:ColorSpace"), b.attribute("oiio:ColorSpace")) << c.name;
        EXPECT_EQ(a.attribute(filmcomp::nodes::kExrColorSpaceAttribute),
                  b.attribute(filmcomp::nodes::kExrColorSpaceAttribute)) << c.name;
    }
    EXPECT_EQ(stored(dir.file("secondfloat.exr")).attribute(filmcomp::nodes::kExrColorSpaceAttribute), "ACEScg");
}

}  // namespace
