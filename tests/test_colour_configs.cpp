// Colour management seen from the command line, under three kinds of OpenColorIO config: the
// shipped one, an ACES-style studio config and a minimal one (both written by the test), and
// Blender's when it is installed. Every expected pixel comes from OpenColorIO's own processors
// built from the same config file, never from filmcomp's code, so these tests say whether
// filmcomp applies the config's transforms where the policy says it must (colorspace: auto on
// Read and Write, ColorSpace, Merge, Write's display/view), not merely whether it agrees with
// itself. Also: which config is found ($OCIO, else the one installed beside the program), and
// what the errors say.
#include "tests/colour_configs.h"
#include "tests/robustness/robustness_util.h"
#include "tests/test_util.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glob.h>

namespace {

namespace fs = std::filesystem;
namespace colour = filmcomp::testing::colour;
using colour::Image;
using filmcomp::testing::CliJob;
using filmcomp::testing::CliResult;
using filmcomp::testing::runCli;
using filmcomp::testing::runConcurrently;
using filmcomp::testing::shellQuote;
using filmcomp::testing::TempDir;
using filmcomp::testing::robustness::cleanFailure;
using filmcomp::testing::robustness::succeeded;
using ::testing::HasSubstr;

constexpr int kWidth = 16, kHeight = 8;
constexpr size_t kValues = size_t(kWidth) * kHeight * 3;

const std::string kShippedConfig = std::string(FILMCOMP_SOURCE_DIR) + "/nodes/ocio/config.ocio";

// --- Test images --------------------------------------------------------------------------------

// Scene-linear values from 0 to 3: black, the toe, mid-grey, white and highlights, each channel
// different so a swapped or shared channel shows.
std::vector<float> linearValues() {
    std::vector<float> v(kValues);
    for (size_t i = 0; i < kValues; ++i) v[i] = float((i * 7) % 97) / 32.0f;
    v[0] = 0.0f;
    v[1] = 0.0015f;  // below the sRGB and ACEScct breaks
    v[2] = 0.18f;
    return v;
}

// Integer codes covering the range (`step` is prime to it, so every channel differs), with the
// first and last code included.
std::vector<float> codes(int top, int step, int offset) {
    std::vector<float> v(kValues);
    for (size_t i = 0; i < kValues; ++i) v[i] = float((i * size_t(step) + size_t(offset)) % size_t(top + 1));
    v[0] = 0;
    v[1] = float(top);
    return v;
}
std::vector<float> codes8() { return codes(255, 37, 5); }
std::vector<float> codes16() { return codes(65535, 4099, 17); }

std::vector<float> normalised(std::vector<float> codes, float top) {
    for (float& c : codes) c /= top;
    return codes;
}

void writeExrFile(const std::string& path, const std::vector<float>& values,
                  const std::map<std::string, std::string>& attributes = {}) {
    colour::writeImage(path, kWidth, kHeight, OIIO::TypeDesc::FLOAT, values, attributes);
}

// --- Comparisons --------------------------------------------------------------------------------

// Every test image is kWidth x kHeight RGB.
::testing::AssertionResult sameShape(const Image& got, const std::string& what) {
    if (got.width == kWidth && got.height == kHeight && got.channels == 3) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << what << ": " << got.width << "x" << got.height << " with " << got.channels
                                         << " channels, expected " << kWidth << "x" << kHeight << " RGB";
}

// A float file against OCIO's answer: both ran OCIO's CPU ops, maybe optimised differently, so
// a relative 2e-5 (any real colour-space mistake is thousands of times larger).
::testing::AssertionResult sameFloats(const Image& got, const std::vector<float>& expected,
                                      const std::string& what) {
    if (::testing::AssertionResult shape = sameShape(got, what); !shape) return shape;
    for (size_t i = 0; i < expected.size(); ++i) {
        const double tolerance = 2e-5 * std::max(1.0, std::fabs(double(expected[i])));
        if (!(std::fabs(double(got.pixels[i]) - double(expected[i])) <= tolerance))
            return ::testing::AssertionFailure() << what << ": value " << i << " (pixel " << i / 3 << ", channel "
                                                 << i % 3 << ") is " << got.pixels[i] << ", OpenColorIO says "
                                                 << expected[i];
    }
    return ::testing::AssertionSuccess();
}

// An integer file (read back normalised) against OCIO's answer clamped to [0, 1]: within half a
// code of rounding plus the float tolerance.
::testing::AssertionResult sameCodes(const Image& got, const std::vector<float>& expected, double top,
                                     const std::string& what) {
    if (::testing::AssertionResult shape = sameShape(got, what); !shape) return shape;
    for (size_t i = 0; i < expected.size(); ++i) {
        const double want = std::clamp(double(expected[i]), 0.0, 1.0);
        if (!(std::fabs(double(got.pixels[i]) - want) <= 0.5 / top + 2e-5))
            return ::testing::AssertionFailure() << what << ": value " << i << " (pixel " << i / 3 << ", channel "
                                                 << i % 3 << ") is code " << got.pixels[i] * top
                                                 << ", OpenColorIO says " << want * top;
    }
    return ::testing::AssertionSuccess();
}

bool sameBits(const Image& a, const Image& b) {
    return a.width == b.width && a.height == b.height && a.channels == b.channels && a.pixels == b.pixels;
}

std::vector<float> plus(const std::vector<float>& a, const std::vector<float>& b) {
    std::vector<float> sum(a.size());
    for (size_t i = 0; i < a.size(); ++i) sum[i] = a[i] + b[i];
    return sum;
}

// --- Running scenes -----------------------------------------------------------------------------

std::string ocioPrefix(const std::string& path) { return "OCIO=" + shellQuote(path); }

// Writes scene `name` (a file of `dir`) with the given node lines and returns the job that
// renders it from `dir` with `prefix` (which says which config the CLI uses).
CliJob sceneJob(const TempDir& dir, const std::string& name, const std::string& nodes,
                        const std::string& prefix) {
    colour::writeText(dir.path() / name, "filmcomp: 1\nnodes:\n" + nodes);
    return {dir.path(), "render " + name, prefix};
}

// --- Configs under test -------------------------------------------------------------------------

// A config and the names the policy must pick in it, by the rules of the spec (worked out here
// by hand from each config's roles, not by asking filmcomp).
struct ConfigCase {
    std::string path;             // the config file
    std::string envPrefix;        // shell text that makes the CLI use it
    std::string pathInErrors;     // what error messages must contain to name the config
    std::string sceneLinear;      // the scene_linear role's space
    std::string displayReferred;  // first non-linear space of matte_paint, texture_paint, color_picking
    std::string otherLinear;      // another linear-light colour space
    struct View {
        std::string display, view, space;  // space: what the pixels are in after it
    };
    std::vector<View> views;
    std::vector<std::string> someKnownSpaces;  // names an "unknown colour space" error must list
};

enum class Kind { Shipped, Aces, Blender };

void PrintTo(Kind kind, std::ostream* out) {
    *out << (kind == Kind::Shipped ? "the shipped config" : kind == Kind::Aces ? "the ACES-style config" : "Blender's config");
}

std::string kindName(const ::testing::TestParamInfo<Kind>& info) {
    switch (info.param) {
        case Kind::Shipped: return "Shipped";
        case Kind::Aces: return "Aces";
        case Kind::Blender: break;
    }
    return "Blender";
}

// Blender's config, when Debian's blender-data is installed (it is never installed for this
// test): /usr/share/blender/datafiles/..., or a versioned folder in other builds.
std::string blenderConfig() {
    glob_t found{};
    std::string path;
    for (const char* pattern : {"/usr/share/blender/datafiles/colormanagement/config.ocio",
                                "/usr/share/blender/*/datafiles/colormanagement/config.ocio"}) {
        if (path.empty() && ::glob(pattern, 0, nullptr, &found) == 0 && found.gl_pathc > 0) path = found.gl_pathv[0];
        ::globfree(&found);
        found = glob_t{};
    }
    return path;
}

// Fills `c` for `kind`; an empty return means the case can run, else it says why not.
std::string configCase(Kind kind, const TempDir& dir, ConfigCase& c) {
    switch (kind) {
        case Kind::Shipped:
            // The program must find it by itself: $OCIO is removed from its environment.
            c.path = kShippedConfig;
            c.envPrefix = "env -u OCIO";
            c.pathInErrors = "share/filmcomp/ocio/config.ocio";
            c.sceneLinear = "linear";
            c.displayReferred = "sRGB";
            c.otherLinear = "ACEScg";
            c.views = {{"sRGB", "Standard", "sRGB"}};
            c.someKnownSpaces = {"linear", "sRGB", "ACEScg", "raw"};
            return "";
        case Kind::Aces:
            c.path = dir.file("aces.ocio");
            colour::writeText(c.path, colour::acesConfigText());
            c.envPrefix = ocioPrefix(c.path);
            c.pathInErrors = c.path;
            c.sceneLinear = "ACES - ACEScg";
            c.displayReferred = "Utility - sRGB - Texture";  // matte_paint
            c.otherLinear = "Utility - Linear - Rec.709";
            c.views = {{"sRGB", "ACES", "Output - sRGB"}, {"sRGB", "Film", "Display - sRGB"}};
            c.someKnownSpaces = {"ACES - ACEScg", "ACES - ACEScct", "Utility - Raw"};
            return "";
        case Kind::Blender:
            break;
    }
    c.path = blenderConfig();
    if (c.path.empty()) return "Blender's OCIO config is not installed";
    const auto config = colour::loadConfig(c.path);
    c.envPrefix = ocioPrefix(c.path);
    c.pathInErrors = c.path;
    c.sceneLinear = config->getColorSpace("scene_linear")->getName();
    // Blender maps matte_paint and texture_paint to linear spaces; color_picking is sRGB.
    c.displayReferred = "sRGB";
    for (const char* name : {"ACEScg", "Linear ACEScg", "ACES2065-1", "Linear ACES"})
        if (config->getColorSpace(name)) {
            c.otherLinear = config->getColorSpace(name)->getName();
            break;
        }
    if (c.otherLinear.empty()) return "this Blender config has no ACES linear space";
    c.views = {{"sRGB", "Standard", "sRGB"}};
    c.someKnownSpaces = {c.sceneLinear, "sRGB"};
    return "";
}

// One render per config of everything the pipeline tests look at (a CLI run costs far more
// than the pixels), made by the first of them; each test then checks its own outputs.
struct PipelineSession {
    TempDir dir;
    ConfigCase c;
    std::string skipped;  // why the config cannot be tested, or ""
    std::string scene;
    CliResult result;

    std::string file(const std::string& name) const { return dir.file(name); }
    Image read(const std::string& name) const { return colour::readImage(dir.file(name)); }

    explicit PipelineSession(Kind kind) {
        skipped = configCase(kind, dir, c);
        if (!skipped.empty()) return;
        colour::writeImage(file("in8.png"), kWidth, kHeight, OIIO::TypeDesc::UINT8, codes8());
        colour::writeImage(file("in16.png"), kWidth, kHeight, OIIO::TypeDesc::UINT16, codes16());
        writeExrFile(file("in.exr"), linearValues());
        colour::writeImage(file("linear.png"), kWidth, kHeight, OIIO::TypeDesc::UINT16, linearPngCodes(),
                           {{"oiio:ColorSpace", "Linear"}});
        scene = "  - {id: png8, type: Read, file: in8.png}\n"
                "  - {id: png16, type: Read, file: in16.png}\n"
                "  - {id: exr, type: Read, file: in.exr}\n"
                "  - {id: lin, type: Read, file: linear.png}\n"
                "  - {id: cs, type: ColorSpace, in: exr, to: " + c.otherLinear + "}\n"
                "  - {id: w_png8, type: Write, in: png8, file: png8.exr}\n"
                "  - {id: w_png16, type: Write, in: png16, file: png16.exr}\n"
                "  - {id: w_exr8, type: Write, in: exr, file: exr8.png}\n"
                "  - {id: w_exr16, type: Write, in: exr, file: exr16.png, bits: 16}\n"
                "  - {id: w_tif16, type: Write, in: exr, file: exr16.tif}\n"
                "  - {id: w_other, type: Write, in: cs, file: other.exr}\n"
                "  - {id: w_other_tif, type: Write, in: cs, file: other_float.tif, bits: float}\n"
                "  - {id: w_lin, type: Write, in: lin, file: linear.exr}\n";
        for (size_t i = 0; i < c.views.size(); ++i) {
            const std::string dv = ", display: " + c.views[i].display + ", view: " + c.views[i].view + "}\n";
            const std::string n = std::to_string(i);
            scene += "  - {id: view_exr" + n + ", type: Write, in: exr, file: view" + n + ".exr" + dv;
            scene += "  - {id: view_png" + n + ", type: Write, in: exr, file: view" + n + ".png, bits: 16" + dv;
            scene += "  - {id: view_other" + n + ", type: Write, in: cs, file: view_other" + n + ".exr" + dv;
        }
        result = runCli(sceneJob(dir, "scene.yaml", scene, c.envPrefix));
    }

    // A 16-bit PNG tagged linear; its first value is 0.24.
    static std::vector<float> linearPngCodes() {
        std::vector<float> codes = codes16();
        codes[0] = std::round(0.24f * 65535);
        return codes;
    }
};

PipelineSession& pipelineSession(Kind kind) {
    static std::map<Kind, std::unique_ptr<PipelineSession>> sessions;
    std::unique_ptr<PipelineSession>& session = sessions[kind];
    if (!session) session = std::make_unique<PipelineSession>(kind);
    return *session;
}

class ColourConfigPipeline : public ::testing::TestWithParam<Kind> {
protected:
    void SetUp() override {
        s_ = &pipelineSession(GetParam());
        if (!s_->skipped.empty()) GTEST_SKIP() << s_->skipped;
        ASSERT_TRUE(succeeded(s_->result)) << "the scene, under " << s_->c.path << ":\n" << s_->scene;
    }
    const ConfigCase& c() const { return s_->c; }
    Image read(const std::string& name) const { return s_->read(name); }
    std::vector<float> convert(const std::string& from, const std::string& to, const std::vector<float>& v) const {
        return colour::ocioConvert(c().path, from, to, v);
    }

    PipelineSession* s_ = nullptr;
};

// Integer files read with `colorspace: auto` are display-referred: PNG's tag is OIIO's generic
// "sRGB", which means the config's display-referred role (or its own "sRGB" space); the graph
// gets scene-linear light, and an EXR written with auto holds the scene_linear role's pixels.
TEST_P(ColourConfigPipeline, PngAutoReadDecodesTheDisplayRoleToSceneLinear) {
    const Image out8 = read("png8.exr"), out16 = read("png16.exr");
    EXPECT_TRUE(sameFloats(out8, convert(c().displayReferred, c().sceneLinear, normalised(codes8(), 255)),
                           "8-bit PNG -> EXR"));
    EXPECT_TRUE(sameFloats(out16, convert(c().displayReferred, c().sceneLinear, normalised(codes16(), 65535)),
                           "16-bit PNG -> EXR"));
    EXPECT_EQ(out8.attribute("colorSpace"), c().sceneLinear);
    EXPECT_EQ(out16.attribute("colorSpace"), c().sceneLinear);
}

// A float EXR (OIIO calls every EXR "Linear") is in the scene_linear role; integer files written
// with auto get the display-referred role's encoding, and PNG says so in its tag.
TEST_P(ColourConfigPipeline, ExrAutoWriteToIntegerFilesEncodesTheDisplayRole) {
    const std::vector<float> expected = convert(c().sceneLinear, c().displayReferred, linearValues());
    const Image png8 = read("exr8.png"), png16 = read("exr16.png");
    EXPECT_TRUE(sameCodes(png8, expected, 255, "EXR -> 8-bit PNG"));
    EXPECT_TRUE(sameCodes(png16, expected, 65535, "EXR -> 16-bit PNG"));
    EXPECT_TRUE(sameCodes(read("exr16.tif"), expected, 65535, "EXR -> 16-bit TIFF"));
    EXPECT_EQ(png8.attribute("oiio:ColorSpace"), c().displayReferred);
    EXPECT_EQ(png16.attribute("oiio:ColorSpace"), c().displayReferred);
}

// ColorSpace's `from` defaults to the image's own space; a linear result stays as it is in an EXR,
// named in its colorSpace attribute (a float TIFF, which cannot name it, holds scene_linear, as
// reading it back assumes); reading the EXR back keeps it in that space,
// so writing it again changes no pixel, and an integer file made from it is encoded from that
// space (not from scene_linear).
TEST_P(ColourConfigPipeline, ColorSpaceToAnotherLinearSpaceIsKeptAndRoundTrips) {
    const Image other = read("other.exr");
    EXPECT_TRUE(sameFloats(other, convert(c().sceneLinear, c().otherLinear, linearValues()), "ColorSpace -> EXR"));
    EXPECT_EQ(other.attribute("colorSpace"), c().otherLinear);
    EXPECT_TRUE(sameFloats(read("other_float.tif"), convert(c().otherLinear, c().sceneLinear, other.pixels),
                           "ColorSpace -> float TIFF"));

    TempDir dir;
    const CliResult r = runCli(sceneJob(dir, "again.yaml",
                                                "  - {id: a, type: Read, file: " + s_->file("other.exr") + "}\n"
                                                "  - {id: w, type: Write, in: a, file: again.exr}\n"
                                                "  - {id: p, type: Write, in: a, file: again.png, bits: 16}\n",
                                                c().envPrefix));
    ASSERT_TRUE(succeeded(r));
    const Image again = colour::readImage(dir.file("again.exr"));
    EXPECT_TRUE(sameBits(again, other)) << "Read -> Write of a " << c().otherLinear << " EXR changed its pixels";
    EXPECT_EQ(again.attribute("colorSpace"), c().otherLinear);
    EXPECT_TRUE(sameCodes(colour::readImage(dir.file("again.png")),
                          convert(c().otherLinear, c().displayReferred, other.pixels), 65535,
                          c().otherLinear + " EXR -> 16-bit PNG"));
}

// Write's display/view is OCIO's DisplayViewTransform from the image's own space, in float and
// integer files alike, and the file is tagged with the space the view leaves its pixels in.
TEST_P(ColourConfigPipeline, WriteDisplayViewIsOcioDisplayViewTransform) {
    const std::vector<float> otherPixels = convert(c().sceneLinear, c().otherLinear, linearValues());
    for (size_t i = 0; i < c().views.size(); ++i) {
        const ConfigCase::View& v = c().views[i];
        const std::string n = std::to_string(i), what = v.display + " / " + v.view;
        const std::vector<float> expected =
            colour::ocioDisplayView(c().path, c().sceneLinear, v.display, v.view, linearValues());
        const Image exr = read("view" + n + ".exr"), png = read("view" + n + ".png");
        EXPECT_TRUE(sameFloats(exr, expected, what + " -> EXR"));
        EXPECT_TRUE(sameCodes(png, expected, 65535, what + " -> 16-bit PNG"));
        EXPECT_EQ(exr.attribute("colorSpace"), v.space) << what;
        EXPECT_EQ(png.attribute("oiio:ColorSpace"), v.space) << what;
        // From an image in another space: the view's input is that space, not scene_linear.
        EXPECT_TRUE(sameFloats(read("view_other" + n + ".exr"),
                               colour::ocioDisplayView(c().path, c().otherLinear, v.display, v.view, otherPixels),
                               what + " of a " + c().otherLinear + " image -> EXR"));
    }
}

// OIIO writes a PNG whose spec says oiio:ColorSpace "Linear" with gAMA 1.0 and reads it back as
// "Linear": OIIO's generic word for the scene_linear role, so the codes are light as they are.
TEST_P(ColourConfigPipeline, LinearTagged16BitPngStaysLinear) {
    ASSERT_EQ(read("linear.png").attribute("oiio:ColorSpace"), "Linear") << "OIIO's PNG tagging changed";
    const Image out = read("linear.exr");
    ASSERT_EQ(out.pixels.size(), kValues);
    EXPECT_NEAR(out.pixels[0], 0.24, 1.0 / 65535) << "read as display-encoded, not as linear light";
    EXPECT_TRUE(sameFloats(out, normalised(PipelineSession::linearPngCodes(), 65535), "linear 16-bit PNG -> EXR"));
    EXPECT_EQ(out.attribute("colorSpace"), c().sceneLinear);
}

// An unknown colour space, wherever it is named, is an error naming the config file and
// listing the spaces it has; nothing is written.
TEST_P(ColourConfigPipeline, UnknownColourSpaceNamesTheConfigAndListsKnownSpaces) {
    const std::string in = s_->file("in.exr");
    const std::vector<std::string> scenes = {
        "  - {id: a, type: Read, file: " + in + ", colorspace: No Such Space}\n"
        "  - {id: w, type: Write, in: a, file: out0.exr}\n",
        "  - {id: a, type: Read, file: " + in + "}\n"
        "  - {id: cs, type: ColorSpace, in: a, to: No Such Space}\n"
        "  - {id: w, type: Write, in: cs, file: out1.exr}\n",
        "  - {id: a, type: Read, file: " + in + "}\n"
        "  - {id: cs, type: ColorSpace, in: a, from: No Such Space, to: " + c().otherLinear + "}\n"
        "  - {id: w, type: Write, in: cs, file: out2.exr}\n",
        "  - {id: a, type: Read, file: " + in + "}\n"
        "  - {id: w, type: Write, in: a, file: out3.exr, colorspace: No Such Space}\n",
    };
    TempDir dir;
    std::vector<CliJob> jobs;
    for (size_t i = 0; i < scenes.size(); ++i)
        jobs.push_back(sceneJob(dir, "s" + std::to_string(i) + ".yaml", scenes[i], c().envPrefix));
    const std::vector<CliResult> results = runConcurrently(jobs);
    std::vector<std::string> mustSay = {"No Such Space", c().pathInErrors};
    mustSay.insert(mustSay.end(), c().someKnownSpaces.begin(), c().someKnownSpaces.end());
    for (size_t i = 0; i < scenes.size(); ++i) {
        EXPECT_TRUE(cleanFailure(results[i], mustSay)) << scenes[i];
        EXPECT_FALSE(fs::exists(dir.file("out" + std::to_string(i) + ".exr"))) << scenes[i];
    }
}

INSTANTIATE_TEST_SUITE_P(ColourConfig, ColourConfigPipeline,
                         ::testing::Values(Kind::Shipped, Kind::Aces, Kind::Blender), kindName);

// --- The ACES-style config in particular -----------------------------------------------------

// One render (made by the first test that needs it) of the files several tests below look at.
struct AcesSession {
    TempDir dir;
    std::string config = dir.file("aces.ocio");
    std::string scene;
    CliResult result;
    std::vector<float> mergeB = [] {
        std::vector<float> b = linearValues();
        std::reverse(b.begin(), b.end());
        return b;
    }();

    std::string file(const std::string& name) const { return dir.file(name); }

    AcesSession() {
        colour::writeText(config, colour::acesConfigText());
        // Stored names.
        colour::writeImage(file("log.png"), kWidth, kHeight, OIIO::TypeDesc::UINT8, codes8(),
                           {{"oiio:ColorSpace", "ACES - ACEScct"}});
        writeExrFile(file("rec709.exr"), linearValues(), {{"colorSpace", "Utility - Linear - Rec.709"}});
        writeExrFile(file("cct.exr"), normalised(codes8(), 255), {{"colorSpace", "ACES - ACEScct"}});
        // File rules.
        colour::writeImage(file("plate_acescct.tif"), kWidth, kHeight, OIIO::TypeDesc::UINT16, codes16());
        colour::writeImage(file("plate.tif"), kWidth, kHeight, OIIO::TypeDesc::UINT16, codes16());
        colour::writeImage(file("float.tif"), kWidth, kHeight, OIIO::TypeDesc::FLOAT, linearValues());
        // Plain scene-linear input, and a Rec.709 one for Merge.
        writeExrFile(file("in.exr"), linearValues());
        writeExrFile(file("merge_b.exr"), mergeB, {{"colorSpace", "Utility - Linear - Rec.709"}});
        scene = "  - {id: log, type: Read, file: log.png}\n"
                "  - {id: rec709, type: Read, file: rec709.exr}\n"
                "  - {id: cct, type: Read, file: cct.exr}\n"
                "  - {id: w_log, type: Write, in: log, file: log.exr}\n"
                "  - {id: w_rec709, type: Write, in: rec709, file: rec709_out.exr}\n"
                "  - {id: w_cct, type: Write, in: cct, file: cct_out.exr}\n"
                "  - {id: rule, type: Read, file: plate_acescct.tif}\n"
                "  - {id: untagged, type: Read, file: plate.tif}\n"
                "  - {id: float, type: Read, file: float.tif}\n"
                "  - {id: w_rule, type: Write, in: rule, file: rule.exr}\n"
                "  - {id: w_untagged, type: Write, in: untagged, file: untagged.exr}\n"
                "  - {id: w_float, type: Write, in: float, file: float.exr}\n"
                "  - {id: raw, type: Read, file: in.exr, colorspace: Utility - Raw}\n"
                "  - {id: w_raw, type: Write, in: raw, file: raw.exr}\n"
                "  - {id: raw_cs, type: ColorSpace, in: raw, from: Utility - Linear - Rec.709, to: ACES - ACEScg}\n"
                "  - {id: w_raw_cs, type: Write, in: raw_cs, file: raw_converted.exr}\n"
                "  - {id: cg, type: Read, file: in.exr}\n"
                "  - {id: mb, type: Read, file: merge_b.exr}\n"
                "  - {id: m1, type: Merge, in: cg, b: mb, operation: plus}\n"
                "  - {id: m2, type: Merge, in: mb, b: cg, operation: plus}\n"
                "  - {id: w_m1, type: Write, in: m1, file: m1.exr}\n"
                "  - {id: w_m2, type: Write, in: m2, file: m2.exr}\n"
                "  - {id: w_dpx, type: Write, in: cg, file: out.dpx}\n"
                "  - {id: to_cct, type: ColorSpace, in: cg, to: ACES - ACEScct}\n"
                "  - {id: w_cct_png, type: Write, in: to_cct, file: kept_cct.png, bits: 16}\n"
                "  - {id: w_cct_exr, type: Write, in: to_cct, file: kept_cct.exr}\n"
                "  - {id: w_explicit, type: Write, in: cg, file: explicit_cct.exr, colorspace: ACES - ACEScct}\n"
                "  - {id: w_explicit_png, type: Write, in: cg, file: explicit_709.png, bits: 16, colorspace: Utility - Linear - Rec.709}\n";
        result = runCli(sceneJob(dir, "scene.yaml", scene, ocioPrefix(config)));
    }
};

class ColourConfigAces : public ::testing::Test {
protected:
    // The shared render, for the tests that check its outputs.
    const AcesSession& session() {
        static AcesSession s;
        EXPECT_TRUE(succeeded(s.result)) << "the scene, under " << s.config << ":\n" << s.scene;
        return s;
    }
    Image read(const std::string& name) { return colour::readImage(session().file(name)); }
    std::vector<float> convert(const std::string& from, const std::string& to, const std::vector<float>& v) {
        return colour::ocioConvert(config_, from, to, v);
    }
    // Renders scenes of their own, at once, under `config` (default: a fresh copy of the ACES-style one).
    std::vector<CliResult> renderAll(const std::vector<std::string>& scenes, const std::string& config = "") {
        std::vector<CliJob> jobs;
        for (size_t i = 0; i < scenes.size(); ++i)
            jobs.push_back(sceneJob(dir_, "s" + std::to_string(i) + ".yaml", scenes[i],
                                    ocioPrefix(config.empty() ? config_ : config)));
        return runConcurrently(jobs);
    }
    void SetUp() override { colour::writeText(config_, colour::acesConfigText()); }

    TempDir dir_;
    const std::string config_ = dir_.file("aces.ocio");
};

// The config's matrices are derived from the primaries in colour_configs.h; these are the
// published ones they must equal: ACES 1.0.3 OCIO config "Utility - Linear - sRGB" to_reference
// (Rec.709 D65 -> AP0, Bradford) and S-2014-004 (ACEScg) AP1 -> AP0.
TEST_F(ColourConfigAces, ConfigMatricesAreThePublishedOnes) {
    const colour::Mat3 rec709 = {0.439632981919, 0.382988698152, 0.177378319929, 0.0897764429588, 0.813439428749,
                                 0.0967841282921, 0.0175411703831, 0.111546553302, 0.870912276323};
    const colour::Mat3 ap1 = {0.6954522414, 0.1406786965, 0.1638690622, 0.0447945634, 0.8596711185,
                              0.0955343182, -0.0055258826, 0.0040252103, 1.0015006723};
    const colour::Mat3 gotRec709 = colour::rgbToRgb(colour::kRec709, colour::kAp0);
    const colour::Mat3 gotAp1 = colour::rgbToRgb(colour::kAp1, colour::kAp0);
    for (size_t i = 0; i < 9; ++i) {
        EXPECT_NEAR(gotRec709[i], rec709[i], 1e-9) << i;
        EXPECT_NEAR(gotAp1[i], ap1[i], 1e-9) << i;
    }
    // And OCIO loads and validates it, with no colour space a shipped-config name could reach.
    const auto config = colour::loadConfig(config_);
    for (const char* name : {"sRGB", "linear", "raw", "ACEScg"}) EXPECT_FALSE(config->getColorSpace(name)) << name;
}

// The name a file stores wins when the config knows it: a PNG's oiio:ColorSpace text naming a
// log space is decoded from that space, an EXR's colorSpace attribute naming a linear space
// keeps its pixels untouched and its name, and one naming a log space is decoded to scene_linear.
TEST_F(ColourConfigAces, StoredColourSpaceNamesAreHonoured) {
    ASSERT_EQ(read("log.png").attribute("oiio:ColorSpace"), "ACES - ACEScct") << "OIIO's PNG tagging changed";
    const Image log = read("log.exr"), rec709 = read("rec709_out.exr"), cct = read("cct_out.exr");
    EXPECT_TRUE(sameFloats(log, convert("ACES - ACEScct", "ACES - ACEScg", normalised(codes8(), 255)),
                           "ACEScct-tagged PNG -> EXR"));
    EXPECT_EQ(log.attribute("colorSpace"), "ACES - ACEScg");
    EXPECT_EQ(rec709.pixels, linearValues()) << "a linear Rec.709 EXR was converted on its way through";
    EXPECT_EQ(rec709.attribute("colorSpace"), "Utility - Linear - Rec.709");
    EXPECT_TRUE(sameFloats(cct, convert("ACES - ACEScct", "ACES - ACEScg", normalised(codes8(), 255)),
                           "ACEScct EXR -> EXR"));
    EXPECT_EQ(cct.attribute("colorSpace"), "ACES - ACEScg");
}

// Untagged files (OIIO's TIFF reader reports no colour space) follow the config's file rules,
// except its Default rule: "*_acescct.tif" is ACEScct; other integer files are in the
// display-referred role (matte_paint), float ones in scene_linear.
TEST_F(ColourConfigAces, FileRulesChooseTheSpaceOfUntaggedFiles) {
    const AcesSession& s = session();
    for (const char* name : {"plate_acescct.tif", "plate.tif", "float.tif"})
        ASSERT_EQ(read(name).attribute("oiio:ColorSpace"), "") << name << ": OIIO's TIFF tagging changed";
    const auto config = colour::loadConfig(config_);
    ASSERT_STREQ(config->getColorSpaceFromFilepath(s.file("plate_acescct.tif").c_str()), "ACES - ACEScct");
    ASSERT_STREQ(config->getColorSpaceFromFilepath(s.file("plate.tif").c_str()), "default");  // the Default rule
    EXPECT_TRUE(sameFloats(read("rule.exr"), convert("ACES - ACEScct", "ACES - ACEScg", normalised(codes16(), 65535)),
                           "file rule 'Log plates'"));
    EXPECT_TRUE(sameFloats(read("untagged.exr"),
                           convert("Utility - sRGB - Texture", "ACES - ACEScg", normalised(codes16(), 65535)),
                           "untagged 16-bit TIFF"));
    EXPECT_EQ(read("float.exr").pixels, linearValues()) << "an untagged float TIFF is not scene_linear";
}

// The display-referred role is the first of matte_paint, texture_paint, color_picking that is
// not linear light: with matte_paint linear (as in Blender's config) it is texture_paint, here a
// log space, for reading PNGs and for writing them.
TEST_F(ColourConfigAces, DisplayReferredRoleSkipsLinearRoles) {
    const std::string variant = dir_.file("aces_variant.ocio");
    colour::writeText(variant, colour::acesConfigText({true}));
    colour::writeImage(dir_.file("in.png"), kWidth, kHeight, OIIO::TypeDesc::UINT8, codes8());
    writeExrFile(dir_.file("in.exr"), linearValues());
    const CliResult r = renderAll({"  - {id: a, type: Read, file: in.png}\n"
                                   "  - {id: b, type: Read, file: in.exr}\n"
                                   "  - {id: wa, type: Write, in: a, file: out.exr}\n"
                                   "  - {id: wb, type: Write, in: b, file: out.png, bits: 16}\n"},
                                  variant)
                            .front();
    ASSERT_TRUE(succeeded(r));
    EXPECT_TRUE(sameFloats(colour::readImage(dir_.file("out.exr")),
                           colour::ocioConvert(variant, "ACES - ACEScct", "ACES - ACEScg", normalised(codes8(), 255)),
                           "PNG -> EXR (texture_paint)"));
    const Image png = colour::readImage(dir_.file("out.png"));
    EXPECT_TRUE(sameCodes(png, colour::ocioConvert(variant, "ACES - ACEScg", "ACES - ACEScct", linearValues()), 65535,
                          "EXR -> PNG (texture_paint)"));
    EXPECT_EQ(png.attribute("oiio:ColorSpace"), "ACES - ACEScct");
}

// Data has no colour: a data image passes through untouched and tagged, and converting it needs
// an explicit `from:` (then it is converted from that space).
TEST_F(ColourConfigAces, DataImagesAreKeptAndNeedAnExplicitFrom) {
    const Image raw = read("raw.exr");
    EXPECT_EQ(raw.pixels, linearValues());
    EXPECT_EQ(raw.attribute("colorSpace"), "Utility - Raw");
    EXPECT_TRUE(sameFloats(read("raw_converted.exr"),
                           convert("Utility - Linear - Rec.709", "ACES - ACEScg", linearValues()),
                           "data read, then ColorSpace from: Rec.709"));
    writeExrFile(dir_.file("in.exr"), linearValues());
    const CliResult r = renderAll({"  - {id: a, type: Read, file: in.exr, colorspace: Utility - Raw}\n"
                                   "  - {id: cs, type: ColorSpace, in: a, to: ACES - ACEScg}\n"
                                   "  - {id: w, type: Write, in: cs, file: out.exr}\n"})
                            .front();
    EXPECT_TRUE(cleanFailure(r, {"Utility - Raw", "from"}));
    EXPECT_FALSE(fs::exists(dir_.file("out.exr")));
}

// Merge brings B into A's colour space before combining (here `plus`, so the sum shows both).
TEST_F(ColourConfigAces, MergeConvertsBIntoTheSpaceOfA) {
    const std::vector<float>& b = session().mergeB;
    const Image m1 = read("m1.exr"), m2 = read("m2.exr");
    EXPECT_TRUE(sameFloats(m1, plus(linearValues(), convert("Utility - Linear - Rec.709", "ACES - ACEScg", b)),
                           "ACEScg plus Rec.709"));
    EXPECT_EQ(m1.attribute("colorSpace"), "ACES - ACEScg");
    EXPECT_TRUE(sameFloats(m2, plus(b, convert("ACES - ACEScg", "Utility - Linear - Rec.709", linearValues())),
                           "Rec.709 plus ACEScg"));
    EXPECT_EQ(m2.attribute("colorSpace"), "Utility - Linear - Rec.709");
}

TEST_F(ColourConfigAces, MergeOfDataWithColourIsAnErrorNamingBoth) {
    writeExrFile(dir_.file("in.exr"), linearValues());
    const std::vector<std::string> orders = {"in: cg, b: raw", "in: raw, b: cg"};
    std::vector<std::string> scenes;
    for (size_t i = 0; i < orders.size(); ++i)
        scenes.push_back("  - {id: cg, type: Read, file: in.exr}\n"
                         "  - {id: raw, type: Read, file: in.exr, colorspace: Utility - Raw}\n"
                         "  - {id: m, type: Merge, " + orders[i] + ", operation: plus}\n"
                         "  - {id: w, type: Write, in: m, file: out" + std::to_string(i) + ".exr}\n");
    const std::vector<CliResult> results = renderAll(scenes);
    for (size_t i = 0; i < orders.size(); ++i) {
        EXPECT_TRUE(cleanFailure(results[i], {"ACES - ACEScg", "Utility - Raw"})) << orders[i];
        EXPECT_FALSE(fs::exists(dir_.file("out" + std::to_string(i) + ".exr")));
    }
}

// Unknown display or view: the error names the config and lists what it has.
TEST_F(ColourConfigAces, UnknownDisplayOrViewListsTheKnownOnes) {
    writeExrFile(dir_.file("in.exr"), linearValues());
    const std::vector<CliResult> results =
        renderAll({"  - {id: a, type: Read, file: in.exr}\n"
                   "  - {id: w, type: Write, in: a, file: out0.png, display: Monitor, view: ACES}\n",
                   "  - {id: a, type: Read, file: in.exr}\n"
                   "  - {id: w, type: Write, in: a, file: out1.png, display: sRGB, view: Standard}\n"});
    EXPECT_TRUE(cleanFailure(results[0], {"Monitor", config_, "sRGB"}));
    EXPECT_TRUE(cleanFailure(results[1], {"Standard", config_, "ACES", "Film", "Raw"}));
    EXPECT_FALSE(fs::exists(dir_.file("out0.png")));
    EXPECT_FALSE(fs::exists(dir_.file("out1.png")));
}

// DPX is an integer format: auto encodes linear light to the display-referred role.
TEST_F(ColourConfigAces, DpxAutoWriteEncodesTheDisplayRole) {
    const Image dpx = read("out.dpx");
    const int bits = dpx.spec.get_int_attribute("oiio:BitsPerSample", int(dpx.spec.format.size() * 8));
    ASSERT_GE(bits, 8);
    EXPECT_TRUE(sameCodes(dpx, convert("ACES - ACEScg", "Utility - sRGB - Texture", linearValues()),
                          double((1 << bits) - 1), "EXR -> DPX"));
}

// Write's auto keeps an image that is not linear light in its own space, in integer and float
// files alike (a ColorSpace to ACEScct is not encoded again); an explicit colorspace converts to
// that space, even a linear one in an integer file.
TEST_F(ColourConfigAces, WriteAutoKeepsNonLinearSpacesAndExplicitNamesConvert) {
    const std::vector<float> cct = convert("ACES - ACEScg", "ACES - ACEScct", linearValues());
    const Image png = read("kept_cct.png"), exr = read("kept_cct.exr"), explicitExr = read("explicit_cct.exr");
    EXPECT_TRUE(sameCodes(png, cct, 65535, "ACEScct image -> 16-bit PNG, auto"));
    EXPECT_EQ(png.attribute("oiio:ColorSpace"), "ACES - ACEScct");
    EXPECT_TRUE(sameFloats(exr, cct, "ACEScct image -> EXR, auto"));
    EXPECT_EQ(exr.attribute("colorSpace"), "ACES - ACEScct");
    EXPECT_TRUE(sameFloats(explicitExr, cct, "ACEScg image -> EXR, colorspace: ACES - ACEScct"));
    EXPECT_EQ(explicitExr.attribute("colorSpace"), "ACES - ACEScct");
    const Image explicitPng = read("explicit_709.png");
    EXPECT_TRUE(sameCodes(explicitPng, convert("ACES - ACEScg", "Utility - Linear - Rec.709", linearValues()), 65535,
                          "ACEScg image -> 16-bit PNG, colorspace: Utility - Linear - Rec.709"));
    EXPECT_EQ(explicitPng.attribute("oiio:ColorSpace"), "Utility - Linear - Rec.709");
}

// --- A minimal config --------------------------------------------------------------------------

class ColourConfigMinimal : public ::testing::Test {
protected:
    void SetUp() override {
        colour::writeText(config_, colour::minimalConfigText());
        colour::writeImage(dir_.file("in.png"), kWidth, kHeight, OIIO::TypeDesc::UINT8, codes8());
        writeExrFile(dir_.file("in.exr"), linearValues());
    }
    std::vector<CliResult> renderAll(const std::vector<std::string>& scenes) {
        std::vector<CliJob> jobs;
        for (size_t i = 0; i < scenes.size(); ++i)
            jobs.push_back(sceneJob(dir_, "s" + std::to_string(i) + ".yaml", scenes[i], ocioPrefix(config_)));
        return runConcurrently(jobs);
    }
    Image read(const std::string& name) const { return colour::readImage(dir_.file(name)); }

    TempDir dir_;
    const std::string config_ = dir_.file("minimal.ocio");
};

// Float files and explicitly named colour spaces need nothing but what the config has.
TEST_F(ColourConfigMinimal, ExrAndExplicitColourSpacesNeedOnlySceneLinear) {
    ASSERT_TRUE(succeeded(renderAll({"  - {id: a, type: Read, file: in.exr}\n"
                                     "  - {id: w, type: Write, in: a, file: out.exr}\n"
                                     "  - {id: b, type: Read, file: in.png, colorspace: scene}\n"
                                     "  - {id: wb, type: Write, in: b, file: png.exr}\n"
                                     "  - {id: pb, type: Write, in: b, file: png.png, colorspace: scene}\n"})
                              .front()));
    const Image out = read("out.exr");
    EXPECT_EQ(out.pixels, linearValues());
    EXPECT_EQ(out.attribute("colorSpace"), "scene");
    EXPECT_TRUE(sameFloats(read("png.exr"), normalised(codes8(), 255), "PNG (colorspace: scene) -> EXR"));
    const Image png = read("png.png");
    std::vector<float> codes;
    for (float v : png.pixels) codes.push_back(std::round(v * 255));
    EXPECT_EQ(codes, codes8()) << "PNG (scene) -> PNG (scene) changed codes";
}

// Without a display-referred role, auto has no answer for integer files, on Read or on Write:
// the error names the config and the roles it looked for.
TEST_F(ColourConfigMinimal, IntegerFilesWithAutoAreAnErrorNamingTheRoles) {
    const std::vector<CliResult> results = renderAll({"  - {id: a, type: Read, file: in.png}\n"
                                                      "  - {id: w, type: Write, in: a, file: out.exr}\n",
                                                      "  - {id: a, type: Read, file: in.exr}\n"
                                                      "  - {id: w, type: Write, in: a, file: out.png}\n"});
    const std::vector<std::string> mustSay = {config_, "matte_paint", "texture_paint", "color_picking"};
    EXPECT_TRUE(cleanFailure(results[0], mustSay)) << "Read of a PNG";
    EXPECT_TRUE(cleanFailure(results[1], mustSay)) << "Write of a PNG";
    EXPECT_FALSE(fs::exists(dir_.file("out.exr")));
    EXPECT_FALSE(fs::exists(dir_.file("out.png")));
}

// --- Which config -----------------------------------------------------------------------------

// A config that does not load (missing, a syntax error, a failed validation): the error names
// the file and why (for the invalid one, the role pointing nowhere); nothing is written.
TEST(ColourConfigErrors, ConfigsThatDoNotLoadNameTheFileAndWhy) {
    TempDir dir;
    const std::string missing = dir.file("no/such/config.ocio");
    const std::string broken = dir.file("broken.ocio");
    colour::writeText(broken, "ocio_profile_version: 2\ncolorspaces: [ {name: oops\n");
    const std::string invalid = dir.file("invalid.ocio");
    std::string text = colour::minimalConfigText();
    text.replace(text.find("scene_linear: scene"), 19, "scene_linear: nowhere_space");
    colour::writeText(invalid, text);
    const std::vector<std::string> configs = {missing, broken, invalid};
    std::vector<CliJob> jobs;
    for (size_t i = 0; i < configs.size(); ++i)
        jobs.push_back(sceneJob(dir, "s" + std::to_string(i) + ".yaml",
                                "  - {id: c, type: Constant, size: [4, 4]}\n"
                                "  - {id: w, type: Write, in: c, file: out" + std::to_string(i) + ".exr}\n",
                                ocioPrefix(configs[i])));
    const std::vector<CliResult> results = runConcurrently(jobs);
    EXPECT_TRUE(cleanFailure(results[0], {missing, "$OCIO"}));
    EXPECT_TRUE(cleanFailure(results[1], broken));
    EXPECT_TRUE(cleanFailure(results[2], {invalid, "nowhere_space"}));
    for (size_t i = 0; i < configs.size(); ++i) EXPECT_FALSE(fs::exists(dir.file("out" + std::to_string(i) + ".exr")));
}

// $OCIO set but empty is as if unset: the shipped config (which has ACEScg) is used.
TEST(ColourConfigErrors, EmptyOcioMeansTheShippedConfig) {
    TempDir dir;
    const CliResult r = runCli(
        sceneJob(dir, "scene.yaml",
                 "  - {id: c, type: Constant, size: [4, 4], color: [0.5, 0.25, 0.125, 1]}\n"
                 "  - {id: cs, type: ColorSpace, in: c, to: ACEScg}\n"
                 "  - {id: w, type: Write, in: cs, file: out.exr}\n",
                 "OCIO=''"));
    ASSERT_TRUE(succeeded(r));
    EXPECT_EQ(colour::readImage(dir.file("out.exr")).attribute("colorSpace"), "ACEScg");
}

// --- Relocation: an installed program finds the config installed beside it -------------------

// prefix/bin/filmcomp and prefix/share/filmcomp/ocio/config.ocio, as `cmake --install` lays them
// out, in a folder the build knows nothing of; $OCIO removed from the environment.
struct InstalledCopy {
    TempDir dir;
    fs::path prefix = dir.path() / "prefix";
    fs::path program = prefix / "bin" / "filmcomp";
    fs::path config = prefix / "share" / "filmcomp" / "ocio" / "config.ocio";
    fs::path work = dir.path() / "work";

    explicit InstalledCopy(bool withConfig) {
        fs::create_directories(program.parent_path());
        fs::copy_file(FILMCOMP_CLI, program);
        if (withConfig) {
            fs::create_directories(config.parent_path());
            fs::copy_file(kShippedConfig, config);
        }
        fs::create_directories(work);
        writeExrFile((work / "in.exr").string(), linearValues());
        colour::writeText(work / "scene.yaml", "filmcomp: 1\nnodes:\n"
                                               "  - {id: a, type: Read, file: in.exr}\n"
                                               "  - {id: cs, type: ColorSpace, in: a, to: ACEScg}\n"
                                               "  - {id: w, type: Write, in: cs, file: out.exr}\n");
    }
    CliResult render() const { return runCli({work, "render scene.yaml", "env -u OCIO", program.string()}); }
};

TEST(ColourConfigRelocation, InstalledProgramFindsTheConfigBesideIt) {
    const InstalledCopy copy(true);
    ASSERT_TRUE(succeeded(copy.render()));
    const Image out = colour::readImage((copy.work / "out.exr").string());
    EXPECT_EQ(out.attribute("colorSpace"), "ACEScg");
    EXPECT_TRUE(sameFloats(out, colour::ocioConvert(copy.config.string(), "linear", "ACEScg", linearValues()),
                           "installed program, linear -> ACEScg"));
}

// Without share/ the program never falls back on the source tree or the build folder: it uses
// the copy compiled into it, which converts exactly as the shipped file does.
TEST(ColourConfigRelocation, WithoutTheShareFolderTheBuiltInCopyServes) {
    const InstalledCopy copy(false);
    ASSERT_TRUE(succeeded(copy.render()));
    const Image out = colour::readImage((copy.work / "out.exr").string());
    EXPECT_EQ(out.attribute("colorSpace"), "ACEScg");
    EXPECT_TRUE(sameFloats(out, colour::ocioConvert(kShippedConfig, "linear", "ACEScg", linearValues()),
                           "built-in config, linear -> ACEScg"));
}

}  // namespace
