// Read and Write: round trips through the engine into real files, checked with OpenImageIO
// directly, and the guarantees around failures (no half files, old output untouched).
#include "tests/test_util.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

namespace {

namespace fs = std::filesystem;
using filmcomp::Box2i;
using filmcomp::Engine;
using filmcomp::Error;
using filmcomp::GraphBuilder;
using filmcomp::ImageBuffer;
using filmcomp::RenderOptions;
using filmcomp::Value;
using filmcomp::testing::TempDir;
using ::testing::HasSubstr;

// An image as a file holds it, read or written with OIIO and not through filmcomp.
struct FileImage {
    OIIO::ImageSpec spec;
    std::vector<float> pixels;  // interleaved, over the data window

    float at(int x, int y, int c) const {
        return pixels[(size_t(y - spec.y) * size_t(spec.width) + size_t(x - spec.x)) *
                          size_t(spec.nchannels) + size_t(c)];
    }
};

void writeFile(const std::string& path, const FileImage& image) {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << OIIO::geterror();
    ASSERT_TRUE(out->open(path, image.spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data())) << out->geterror();
    ASSERT_TRUE(out->close()) << out->geterror();
}

// The file's values as stored: floats for float files, codes (0..255, 0..65535) when `codes`
// names the integer type; colour exactly as stored, not premultiplied by OIIO.
FileImage readFile(const std::string& path, OIIO::TypeDesc codes = OIIO::TypeDesc::FLOAT) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in) return {};
    FileImage image{in->spec(), {}};
    // Doubles hold every float, half and 16-bit value exactly.
    std::vector<double> values(image.spec.image_pixels() * size_t(image.spec.nchannels));
    EXPECT_TRUE(in->read_image(0, 0, 0, image.spec.nchannels, OIIO::TypeDesc::DOUBLE, values.data()))
        << in->geterror();
    const double top = codes == OIIO::TypeDesc::UINT8 ? 255 : codes == OIIO::TypeDesc::UINT16 ? 65535 : 0;
    for (double v : values) image.pixels.push_back(top ? float(std::round(v * top)) : float(v));
    return image;
}

// `v` rounded to the nearest half (ties to even), the reference for half EXRs: half keeps 10
// fraction bits, and below 2^-14 a fixed step of 2^-24 (subnormals). No overflow in our data.
float nearestHalf(float v) {
    int exponent = 0;
    std::frexp(v, &exponent);  // v = m * 2^exponent with 0.5 <= |m| < 1
    const float step = std::ldexp(1.0f, std::max(exponent - 1, -14) - 10);
    return std::nearbyint(v / step) * step;
}

std::string fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> filesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

// R, G, B, A, Z floats over `window` in a display window (0, 0)-(fullWidth, fullHeight):
// negative, tiny and over-range values in every channel.
FileImage platePixels(const Box2i& window, int fullWidth, int fullHeight) {
    FileImage image;
    image.spec = OIIO::ImageSpec(window.width(), window.height(), 5, OIIO::TypeDesc::FLOAT);
    image.spec.channelnames = {"R", "G", "B", "A", "Z"};
    image.spec.alpha_channel = 3;
    image.spec.z_channel = 4;
    image.spec.x = window.x0;
    image.spec.y = window.y0;
    image.spec.full_x = 0;
    image.spec.full_y = 0;
    image.spec.full_width = fullWidth;
    image.spec.full_height = fullHeight;
    image.pixels.resize(size_t(window.area()) * 5);
    for (size_t i = 0; i < image.pixels.size(); ++i)
        image.pixels[i] = float(std::sin(double(i) * 0.731) * 3.0 + 1e-3 * double(i % 7));
    return image;
}

// A data window that starts left of and above the display window (0, 0)-(40, 30) and ends short
// of its right and bottom edges.
FileImage depthPlate() { return platePixels(Box2i(-5, -3, 32, 26), 40, 30); }

// One row of linear colours whose sRGB codes are known: kLinear[i] encodes to kSrgb8[i] in 8
// bits and kSrgb16[i] in 16 bits (from the sRGB formula; over-range clamps, negatives go to 0).
const std::vector<float> kLinear = {0.0f, 0.001f, 0.01f, 0.05f, 0.18f, 0.5f, 0.9f, 1.0f, 2.0f, -0.1f};
const std::vector<float> kSrgb8 = {0, 3, 25, 63, 118, 188, 243, 255, 255, 0};
const std::vector<float> kSrgb16 = {0, 847, 6544, 16240, 30235, 48192, 62565, 65535, 65535, 0};

// R, G, B shifted along kLinear so a channel mix-up shows; opaque; the display window is the
// data window.
FileImage knownColours() {
    const int n = int(kLinear.size());
    FileImage image;
    image.spec = OIIO::ImageSpec(n, 1, 4, OIIO::TypeDesc::FLOAT);
    image.spec.alpha_channel = 3;
    for (int x = 0; x < n; ++x) {
        for (int c = 0; c < 3; ++c) image.pixels.push_back(kLinear[size_t((x + c) % n)]);
        image.pixels.push_back(1.0f);
    }
    return image;
}

float expectedCode(const std::vector<float>& codes, int x, int c) {
    return codes[size_t((x + c) % int(codes.size()))];
}

// plate (Read) -> out (Write) with extra Write parameters; rendered with small tiles so that
// tiles straddle the negative data window origin.
void readAndWrite(const std::string& source, const std::string& target, Value::Map writeParams = {}) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", source}});
    writeParams.insert(writeParams.begin(), {{"in", "plate"}, {"file", target}});
    g.add("out", "Write", writeParams);
    RenderOptions options;
    options.tileSize = 16;
    Engine(g.build(), options).renderOutputs();
}

TEST(Read, ExrKeepsChannelsWindowsAndExactValues) {
    TempDir dir;
    const FileImage plate = depthPlate();
    writeFile(dir.file("plate.exr"), plate);

    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("plate.exr")}});
    RenderOptions options;
    options.tileSize = 16;
    Engine engine(g.build(), options);
    const filmcomp::ImageInfo info = engine.info("plate");
    EXPECT_EQ(info.channels, (std::vector<std::string>{"R", "G", "B", "A", "Z"}));
    EXPECT_EQ(info.dataWindow, Box2i(-5, -3, 32, 26));
    EXPECT_EQ(info.format, Box2i(0, 0, 40, 30));
    EXPECT_EQ(info.metadata.at("read.colorspace"), "linear");

    const ImageBuffer pixels = engine.render("plate");
    ASSERT_EQ(pixels.box(), info.dataWindow);
    ASSERT_EQ(pixels.channels(), 5);
    EXPECT_EQ(std::vector<float>(pixels.data(), pixels.data() + plate.pixels.size()), plate.pixels);
}

TEST(Write, ExrFloatRoundTripIsExact) {
    TempDir dir;
    const FileImage plate = depthPlate();
    writeFile(dir.file("plate.exr"), plate);
    readAndWrite(dir.file("plate.exr"), dir.file("out.exr"));

    const FileImage out = readFile(dir.file("out.exr"));
    EXPECT_EQ(out.spec.format, OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(out.spec.channelnames, plate.spec.channelnames);
    EXPECT_EQ(Box2i(out.spec.x, out.spec.y, out.spec.x + out.spec.width, out.spec.y + out.spec.height),
              Box2i(-5, -3, 32, 26));
    EXPECT_EQ(Box2i(out.spec.full_x, out.spec.full_y, out.spec.full_x + out.spec.full_width,
                    out.spec.full_y + out.spec.full_height),
              Box2i(0, 0, 40, 30));
    EXPECT_EQ(out.spec.get_string_attribute("compression"), "zip");
    EXPECT_EQ(out.pixels, plate.pixels);
}

// Write pulls its file in bands of 256 rows while the engine computes whole rows of tiles: with
// tiles of 48 rows (bands and tile rows never line up) and a data window from y = -37, every
// pixel must arrive once and exactly, and a file framed to a display window it only partly
// covers must be the same whatever the tiling.
TEST(Write, BandsOfRowsAcrossTileRowsKeepEveryPixel) {
    TempDir dir;
    const FileImage plate = platePixels(Box2i(-5, -37, 60, 650), 64, 600);
    writeFile(dir.file("plate.exr"), plate);
    auto render = [&](const std::string& target, int tileSize) {
        GraphBuilder g;
        g.add("plate", "Read", {{"file", dir.file("plate.exr")}});
        g.add("out", "Write", {{"in", "plate"}, {"file", target}});
        RenderOptions options;
        options.tileSize = tileSize;
        Engine(g.build(), options).renderOutputs();
    };
    render(dir.file("out.exr"), 48);
    const FileImage out = readFile(dir.file("out.exr"));
    EXPECT_EQ(Box2i(out.spec.x, out.spec.y, out.spec.x + out.spec.width, out.spec.y + out.spec.height),
              Box2i(-5, -37, 60, 650));
    EXPECT_EQ(out.pixels, plate.pixels);
    render(dir.file("small.tif"), 48);
    render(dir.file("whole.tif"), 1024);
    EXPECT_EQ(readFile(dir.file("small.tif")).spec.height, 600);
    EXPECT_EQ(readFile(dir.file("small.tif"), OIIO::TypeDesc::UINT16).pixels,
              readFile(dir.file("whole.tif"), OIIO::TypeDesc::UINT16).pixels);
}

TEST(Write, ExrHalfRoundsEachValueToHalf) {
    TempDir dir;
    const FileImage plate = depthPlate();
    writeFile(dir.file("plate.exr"), plate);
    readAndWrite(dir.file("plate.exr"), dir.file("out.exr"),
                 {{"bits", "half"}, {"compression", "piz"}});

    const FileImage out = readFile(dir.file("out.exr"));
    EXPECT_EQ(out.spec.format, OIIO::TypeDesc::HALF);
    EXPECT_EQ(out.spec.get_string_attribute("compression"), "piz");
    EXPECT_EQ(out.spec.channelnames, plate.spec.channelnames);
    ASSERT_EQ(out.pixels.size(), plate.pixels.size());
    for (size_t i = 0; i < plate.pixels.size(); ++i)
        ASSERT_EQ(out.pixels[i], nearestHalf(plate.pixels[i])) << "value " << i;
}

// bits: auto keeps what each channel was in its file, as oiiotool copies: a half EXR with a
// float Z (the usual render) writes half colour and a float Z, bit for bit; a channel no file
// gave (film.L of ToFilmSpace, a Constant) is float; bits: float overrides.
TEST(Write, ExrAutoBitsKeepEachChannelsFileType) {
    TempDir dir;
    FileImage plate = depthPlate();
    plate.spec.set_format(OIIO::TypeDesc::HALF);
    plate.spec.channelformats = {OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF, OIIO::TypeDesc::HALF,
                                 OIIO::TypeDesc::HALF, OIIO::TypeDesc::FLOAT};
    writeFile(dir.file("plate.exr"), plate);
    const FileImage stored = readFile(dir.file("plate.exr"));
    ASSERT_EQ(stored.spec.channelformat(4), OIIO::TypeDesc::FLOAT);

    readAndWrite(dir.file("plate.exr"), dir.file("auto.exr"));
    const FileImage kept = readFile(dir.file("auto.exr"));
    ASSERT_EQ(kept.spec.nchannels, 5);
    for (int c = 0; c < 5; ++c) EXPECT_EQ(kept.spec.channelformat(c), stored.spec.channelformat(c)) << "channel " << c;
    EXPECT_EQ(kept.pixels, stored.pixels);

    readAndWrite(dir.file("plate.exr"), dir.file("float.exr"), {{"bits", "float"}});
    const FileImage asked = readFile(dir.file("float.exr"));
    EXPECT_EQ(asked.spec.format, OIIO::TypeDesc::FLOAT);
    EXPECT_TRUE(asked.spec.channelformats.empty());
    EXPECT_EQ(asked.pixels, stored.pixels);

    // All half: one type for the file. Film-space values (L * F(c), beyond half's range for a
    // bright light) are float; back from film space the colour is half again; a channel a node
    // made (a Constant's) is float.
    plate.spec.channelformats.clear();
    writeFile(dir.file("half.exr"), plate);
    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("half.exr")}});
    g.add("film", "ToFilmSpace", {{"in", "plate"}});
    g.add("back", "FromFilmSpace", {{"in", "film"}});
    g.add("flat", "Constant", {{"size", Value(Value::List{40, 30})}});
    g.add("filmOut", "Write", {{"in", "film"}, {"file", dir.file("film.exr")}});
    g.add("backOut", "Write", {{"in", "back"}, {"file", dir.file("back.exr")}});
    g.add("flatOut", "Write", {{"in", "flat"}, {"file", dir.file("flat.exr")}});
    Engine(g.build(), RenderOptions{}).renderOutputs();
    const FileImage film = readFile(dir.file("film.exr"));
    ASSERT_EQ(film.spec.channelnames.back(), "film.L");
    EXPECT_EQ(film.spec.format, OIIO::TypeDesc::FLOAT);
    EXPECT_TRUE(film.spec.channelformats.empty());
    const FileImage back = readFile(dir.file("back.exr"));
    EXPECT_EQ(back.spec.format, OIIO::TypeDesc::HALF);
    EXPECT_TRUE(back.spec.channelformats.empty());
    EXPECT_EQ(readFile(dir.file("flat.exr")).spec.format, OIIO::TypeDesc::FLOAT);
}

TEST(Write, Png8EncodesSrgbAndRounds) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    readAndWrite(dir.file("colours.exr"), dir.file("out.png"));

    const FileImage out = readFile(dir.file("out.png"), OIIO::TypeDesc::UINT8);
    EXPECT_EQ(out.spec.format, OIIO::TypeDesc::UINT8);
    ASSERT_EQ(out.spec.nchannels, 3);  // PNG's default is channels: rgb
    for (int x = 0; x < out.spec.width; ++x)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(out.at(x, 0, c), expectedCode(kSrgb8, x, c)) << x << "," << c;
}

TEST(Write, Tiff16EncodesSrgbAndRounds) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    readAndWrite(dir.file("colours.exr"), dir.file("out.tif"), {{"channels", "rgba"}});

    const FileImage out = readFile(dir.file("out.tif"), OIIO::TypeDesc::UINT16);
    EXPECT_EQ(out.spec.format, OIIO::TypeDesc::UINT16);
    ASSERT_EQ(out.spec.nchannels, 4);
    // OCIO's sRGB curve is the formula made continuous: within 1e-5, i.e. one 16-bit code.
    for (int x = 0; x < out.spec.width; ++x) {
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(out.at(x, 0, c), expectedCode(kSrgb16, x, c), 1) << x << "," << c;
        EXPECT_EQ(out.at(x, 0, 3), 65535);
    }
}

TEST(Write, TiffHoldsIntegerAndFloatPixels) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    const std::pair<const char*, OIIO::TypeDesc> depths[] = {
        {"8", OIIO::TypeDesc::UINT8}, {"float", OIIO::TypeDesc::FLOAT}};
    for (const auto& [bits, type] : depths) {
        const std::string target = dir.file(std::string("out-") + bits + ".tif");
        readAndWrite(dir.file("colours.exr"), target, {{"bits", bits}});
        const FileImage out = readFile(target);
        EXPECT_EQ(out.spec.format, type) << bits;
        // Float TIFFs stay linear under colorspace: auto; 8-bit ones are sRGB-encoded.
        EXPECT_NEAR(out.at(4, 0, 0), type == OIIO::TypeDesc::UINT8 ? 118 / 255.0f : 0.18f, 1e-3) << bits;
    }
}

TEST(Read, IntegerFilesAreDecodedFromSrgb) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    readAndWrite(dir.file("colours.exr"), dir.file("out16.tif"));
    readAndWrite(dir.file("colours.exr"), dir.file("out8.png"));

    // Back in linear light, within what the codes can tell apart (sRGB's slope near 1 is 2.4).
    for (const auto& [file, tolerance] : {std::pair{"out16.tif", 5e-5}, std::pair{"out8.png", 6e-3}}) {
        GraphBuilder g;
        g.add("plate", "Read", {{"file", dir.file(file)}});
        Engine engine(g.build());
        EXPECT_EQ(engine.info("plate").metadata.at("read.colorspace"), "sRGB");
        const ImageBuffer pixels = engine.render("plate");
        for (int x = 0; x < pixels.box().width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const float expected = std::clamp(kLinear[size_t((x + c) % int(kLinear.size()))], 0.0f, 1.0f);
                EXPECT_NEAR(pixels.pixel(x, 0)[c], expected, tolerance) << file << " " << x << "," << c;
            }
    }
}

TEST(Write, PngStoresUnassociatedAlphaAndReadPremultiplies) {
    TempDir dir;
    // Premultiplied 0.18 grey at half coverage: the file must say "0.18 grey, alpha 0.5".
    FileImage half;
    half.spec = OIIO::ImageSpec(1, 1, 4, OIIO::TypeDesc::FLOAT);
    half.spec.alpha_channel = 3;
    half.pixels = {0.09f, 0.09f, 0.09f, 0.5f};
    writeFile(dir.file("half.exr"), half);
    readAndWrite(dir.file("half.exr"), dir.file("half.png"), {{"channels", "rgba"}});

    const FileImage out = readFile(dir.file("half.png"), OIIO::TypeDesc::UINT8);
    EXPECT_EQ(out.pixels, (std::vector<float>{118, 118, 118, 128}));

    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("half.png")}});
    const ImageBuffer back = Engine(g.build()).render("plate");
    // Code 118 decodes to 0.1812; premultiplied by the stored alpha 128/255.
    EXPECT_NEAR(back.data()[0], 0.1812f * 128 / 255, 1e-4);
    EXPECT_NEAR(back.data()[3], 128 / 255.0f, 1e-6);
}

TEST(Write, PngAndJpegHoldTheDisplayWindow) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    readAndWrite(dir.file("plate.exr"), dir.file("out.png"), {{"channels", "rgba"}});
    readAndWrite(dir.file("plate.exr"), dir.file("out.jpg"));

    for (const char* name : {"out.png", "out.jpg"}) {
        const OIIO::ImageSpec spec = readFile(dir.file(name)).spec;
        EXPECT_EQ(spec.x, 0) << name;
        EXPECT_EQ(spec.y, 0) << name;
        EXPECT_EQ(spec.width, 40) << name;
        EXPECT_EQ(spec.height, 30) << name;
    }
    const FileImage png = readFile(dir.file("out.png"), OIIO::TypeDesc::UINT8);
    EXPECT_EQ(png.spec.channelnames, (std::vector<std::string>{"R", "G", "B", "A"}));
    // The data window ends at (32, 26): beyond it the frame is black and transparent.
    int outside = 0, inside = 0;
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x)
            for (int c = 0; c < 4; ++c)
                (x < 32 && y < 26 ? inside : outside) += png.at(x, y, c) != 0;
    EXPECT_EQ(outside, 0);
    EXPECT_GT(inside, 0);
    EXPECT_EQ(readFile(dir.file("out.jpg")).spec.nchannels, 3);  // JPEG holds no alpha or depth
}

TEST(Write, JpegIsCloseAndHonoursQuality) {
    TempDir dir;
    // A gradient smooth also once sRGB-encoded (so not starting at black, where the curve is
    // steep): the kind of image JPEG is made for.
    FileImage ramp;
    ramp.spec = OIIO::ImageSpec(64, 64, 3, OIIO::TypeDesc::FLOAT);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            ramp.pixels.insert(ramp.pixels.end(), {0.2f + 0.6f * x / 63, 0.2f + 0.6f * y / 63, 0.25f});
    writeFile(dir.file("ramp.exr"), ramp);
    readAndWrite(dir.file("ramp.exr"), dir.file("fine.jpg"));
    readAndWrite(dir.file("ramp.exr"), dir.file("coarse.jpg"), {{"quality", 10}});

    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("fine.jpg")}});
    const ImageBuffer back = Engine(g.build()).render("plate");
    ASSERT_EQ(back.channels(), 3);
    double worst = 0, total = 0;
    for (size_t i = 0; i < ramp.pixels.size(); ++i) {
        const double error = std::fabs(double(back.data()[i]) - ramp.pixels[i]);
        worst = std::max(worst, error);
        total += error;
    }
    EXPECT_LT(worst, 0.04);  // about 4 codes where the sRGB curve is flattest
    EXPECT_LT(total / double(ramp.pixels.size()), 0.004) << "mean " << total / double(ramp.pixels.size());
    EXPECT_LT(fs::file_size(dir.file("coarse.jpg")), fs::file_size(dir.file("fine.jpg")));
}

TEST(Read, GreyPngIsDecodedFromSrgb) {
    TempDir dir;
    FileImage grey;
    grey.spec = OIIO::ImageSpec(1, 1, 1, OIIO::TypeDesc::UINT8);
    grey.pixels = {118 / 255.0f};
    writeFile(dir.file("grey.png"), grey);

    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("grey.png")}});
    const ImageBuffer back = Engine(g.build()).render("plate");
    EXPECT_NEAR(back.data()[0], 0.1812f, 1e-4);  // what sRGB code 118 decodes to
}

TEST(Read, ExplicitColourSpaceConverts) {
    TempDir dir;
    FileImage encoded;
    encoded.spec = OIIO::ImageSpec(1, 1, 4, OIIO::TypeDesc::FLOAT);
    encoded.spec.alpha_channel = 3;
    encoded.pixels = {118 / 255.0f, 1.0f, 0.0f, 0.25f};
    writeFile(dir.file("encoded.exr"), encoded);

    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("encoded.exr")}, {"colorspace", "sRGB"}});
    const ImageBuffer back = Engine(g.build()).render("plate");
    EXPECT_NEAR(back.data()[0], 0.1812f, 1e-4);
    EXPECT_NEAR(back.data()[1], 1.0f, 1e-5);
    EXPECT_EQ(back.data()[3], 0.25f);  // alpha is never converted (and EXR alpha is associated)
}

TEST(Write, ConvertsFromTheColourSpaceItsInputIsTaggedWith) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    // Already sRGB-encoded by ColorSpace: the sRGB PNG must get the same codes, not encode twice.
    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("colours.exr")}});
    g.add("encoded", "ColorSpace", {{"in", "plate"}, {"from", "linear"}, {"to", "sRGB"}});
    g.add("out", "Write", {{"in", "encoded"}, {"file", dir.file("out.png")}});
    Engine(g.build()).renderOutputs();

    const FileImage out = readFile(dir.file("out.png"), OIIO::TypeDesc::UINT8);
    for (int x = 0; x < out.spec.width; ++x)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(out.at(x, 0, c), expectedCode(kSrgb8, x, c)) << x << "," << c;
}

TEST(Write, SceneFileParametersAndRelativePaths) {
    TempDir dir;
    writeFile(dir.file("colours.exr"), knownColours());
    const filmcomp::Scene scene = filmcomp::testing::sceneFromText(R"(filmcomp: 1
nodes:
  - {id: plate, type: Read, file: colours.exr}
  - {id: out, type: Write, in: plate, file: renders/out.png, bits: 16}
)",
                                                                   dir.path().string());
    Engine(scene.graph).renderOutputs();
    const FileImage out = readFile(dir.file("renders/out.png"), OIIO::TypeDesc::UINT16);
    EXPECT_EQ(out.spec.format, OIIO::TypeDesc::UINT16);
    EXPECT_NEAR(out.at(4, 0, 0), expectedCode(kSrgb16, 4, 0), 1);
}

TEST(Write, CreatesMissingFolders) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    const std::string target = dir.file("a/b/c/out.exr");
    readAndWrite(dir.file("plate.exr"), target);
    EXPECT_TRUE(fs::is_regular_file(target));
    EXPECT_EQ(filesIn(dir.file("a/b/c")), std::vector<std::string>{"out.exr"});
}

TEST(Write, ReplacesAnExistingFile) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    { std::ofstream(dir.file("out.exr")) << "an older render"; }
    readAndWrite(dir.file("plate.exr"), dir.file("out.exr"));
    EXPECT_EQ(readFile(dir.file("out.exr")).pixels, depthPlate().pixels);
    EXPECT_EQ(filesIn(dir.path()), (std::vector<std::string>{"out.exr", "plate.exr"}));
}

TEST(Write, FailedRenderLeavesThePreviousOutputUntouched) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    readAndWrite(dir.file("plate.exr"), dir.file("out.exr"));
    const std::string before = fileBytes(dir.file("out.exr"));
    ASSERT_FALSE(before.empty());

    // The same render again, but the plate is now cut short.
    fs::resize_file(dir.file("plate.exr"), fs::file_size(dir.file("plate.exr")) / 2);
    EXPECT_THROW(readAndWrite(dir.file("plate.exr"), dir.file("out.exr")), Error);
    EXPECT_EQ(fileBytes(dir.file("out.exr")), before);
    EXPECT_EQ(filesIn(dir.path()), (std::vector<std::string>{"out.exr", "plate.exr"}));
}

TEST(Write, FailureWhileWritingLeavesNoTemporaryFile) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    // A folder where the image should go: writing succeeds, the final rename cannot.
    fs::create_directories(dir.file("out.exr/keep"));
    try {
        readAndWrite(dir.file("plate.exr"), dir.file("out.exr"));
        FAIL() << "writing over a folder succeeded";
    } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("node 'out'"));
        EXPECT_THAT(e.what(), HasSubstr("cannot write '" + dir.file("out.exr") + "'"));
    }
    EXPECT_EQ(filesIn(dir.path()), (std::vector<std::string>{"out.exr", "plate.exr"}));
    EXPECT_TRUE(fs::is_directory(dir.file("out.exr/keep")));
}

// A black RGB strip, one pixel high: wider than some formats allow.
FileImage strip(int width) {
    FileImage image;
    image.spec = OIIO::ImageSpec(width, 1, 3, OIIO::TypeDesc::FLOAT);
    image.pixels.assign(size_t(width) * 3, 0.0f);
    return image;
}

// readAndWrite's error text, or "" when it worked.
std::string writeError(const std::string& source, const std::string& target) {
    try {
        readAndWrite(source, target);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Write, FailureInsideTheImageLibraryLeavesThePreviousOutputUntouched) {
    TempDir dir;
    writeFile(dir.file("small.exr"), strip(4));
    writeFile(dir.file("wide.exr"), strip(1100000));
    fs::create_directories(dir.file("renders"));
    const std::string target = dir.file("renders/out.png");
    ASSERT_EQ(writeError(dir.file("small.exr"), target), "");
    const std::string before = fileBytes(target);
    // libpng refuses images wider than a million pixels, once the file is already open.
    EXPECT_THAT(writeError(dir.file("wide.exr"), target), HasSubstr("cannot write '" + target + "'"));
    EXPECT_EQ(fileBytes(target), before);
    EXPECT_EQ(filesIn(dir.file("renders")), std::vector<std::string>{"out.png"});
}

TEST(Write, OversizedJpegIsAnErrorNotAnExit) {
    TempDir dir;
    writeFile(dir.file("wide.exr"), strip(70000));
    EXPECT_THAT(writeError(dir.file("wide.exr"), dir.file("wide.jpg")), HasSubstr("at most 65500 pixels"));
    EXPECT_EQ(filesIn(dir.path()), std::vector<std::string>{"wide.exr"});
}

TEST(Read, MissingFileErrorNamesNodeAndPath) {
    TempDir dir;
    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("nowhere.exr")}});
    try {
        Engine(g.build()).render("plate");
        FAIL() << "reading a missing file succeeded";
    } catch (const Error& e) {
        EXPECT_EQ(e.nodeId(), "plate");
        EXPECT_THAT(e.what(), HasSubstr("node 'plate'"));
        EXPECT_THAT(e.what(), HasSubstr("cannot read '" + dir.file("nowhere.exr") + "'"));
    }
}

TEST(Read, CorruptFilesAreErrors) {
    TempDir dir;
    { std::ofstream(dir.file("garbage.exr"), std::ios::binary) << std::string(4096, '\x76'); }
    writeFile(dir.file("short.exr"), depthPlate());
    fs::resize_file(dir.file("short.exr"), fs::file_size(dir.file("short.exr")) * 2 / 3);
    { std::ofstream(dir.file("empty.png"), std::ios::binary); }

    for (const char* name : {"garbage.exr", "short.exr", "empty.png"}) {
        GraphBuilder g;
        g.add("plate", "Read", {{"file", dir.file(name)}});
        try {
            Engine(g.build()).render("plate");
            ADD_FAILURE() << name << " was read";
        } catch (const Error& e) {
            EXPECT_THAT(e.what(), HasSubstr("cannot read '" + dir.file(name) + "'")) << name;
        }
    }
}

// ---- Tiled, multi-part and MIP-mapped files ----------------------------------------------

// `image` written as `path` tiled tileWidth x tileHeight (0 x 0: scanlines), in `type`.
void writeTiled(const std::string& path, FileImage image, int tileWidth, int tileHeight,
                OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT) {
    image.spec.tile_width = tileWidth;
    image.spec.tile_height = tileHeight;
    image.spec.tile_depth = 1;
    image.spec.set_format(type);
    writeFile(path, image);
}

// The Read of `file` rendered with each tile size and thread count: all must equal `expected`.
void expectSameReadEverywhere(const std::string& file, const ImageBuffer& expected) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", file}});
    const auto graph = g.build();
    for (int tileSize : {8, 16, 40, 128})
        for (int threads : {1, 2}) {
            const RenderOptions options = filmcomp::testing::isolatedOptions(threads, tileSize);
            EXPECT_TRUE(filmcomp::testing::sameBits(Engine(graph, options).render("plate"), expected))
                << file << " tile_size " << tileSize << ", " << threads << " threads";
        }
}

ImageBuffer readOnce(const std::string& file) {
    GraphBuilder g;
    g.add("plate", "Read", {{"file", file}});
    return Engine(g.build()).render("plate");
}

// 101 x 77 (no tile size divides it) from (-7, 5), so file tiles and engine tiles never align.
FileImage oddPlate() { return platePixels(Box2i(-7, 5, 94, 82), 96, 90); }

TEST(Read, TiledExrEqualsScanlineForEveryTileShape) {
    TempDir dir;
    const FileImage plate = oddPlate();
    writeTiled(dir.file("scanline.exr"), plate, 0, 0);
    const ImageBuffer expected = readOnce(dir.file("scanline.exr"));
    ASSERT_EQ(expected.box(), Box2i(-7, 5, 94, 82));
    ASSERT_EQ(std::vector<float>(expected.data(), expected.data() + plate.pixels.size()), plate.pixels);
    for (auto [w, h] : {std::pair{16, 16}, std::pair{32, 32}, std::pair{64, 64}, std::pair{48, 20}}) {
        const std::string file = dir.file("tiled" + std::to_string(w) + "x" + std::to_string(h) + ".exr");
        writeTiled(file, plate, w, h);
        ASSERT_EQ(readFile(file).spec.tile_width, w);
        expectSameReadEverywhere(file, expected);
    }
}

TEST(Read, TiledTiff16EqualsStrips) {
    TempDir dir;
    FileImage plate = oddPlate();
    for (float& v : plate.pixels) v = std::fabs(v) / 4;  // within the 16-bit codes
    writeTiled(dir.file("strips.tif"), plate, 0, 0, OIIO::TypeDesc::UINT16);
    const ImageBuffer expected = readOnce(dir.file("strips.tif"));
    for (auto [w, h] : {std::pair{16, 16}, std::pair{64, 32}}) {
        const std::string file = dir.file("tiled" + std::to_string(w) + ".tif");
        writeTiled(file, plate, w, h, OIIO::TypeDesc::UINT16);
        ASSERT_EQ(readFile(file).spec.tile_width, w);
        expectSameReadEverywhere(file, expected);
    }
}

TEST(Read, MultiPartExrGivesThePartsThatShareTheDataWindow) {
    TempDir dir;
    const std::string path = dir.file("parts.exr");
    auto part = [](const char* name, std::vector<std::string> channels, int x0) {
        OIIO::ImageSpec spec(6, 4, int(channels.size()), OIIO::TypeDesc::FLOAT);
        spec.x = x0;
        spec.full_x = 0;
        spec.full_width = 6;
        spec.channelnames = std::move(channels);
        spec.attribute("oiio:subimagename", name);
        return spec;
    };
    const std::vector<OIIO::ImageSpec> parts = {
        part("beauty", {"R", "G", "B"}, 0), part("depth", {"Z"}, 0),
        part("diffuse", {"R", "G", "B"}, 0),  // names taken: diffuse.R, diffuse.G, diffuse.B
        part("shifted", {"S"}, 2),            // another data window: left out
    };
    {
        auto out = OIIO::ImageOutput::create(path);
        ASSERT_TRUE(out->open(path, int(parts.size()), parts.data())) << out->geterror();
        for (size_t p = 0; p < parts.size(); ++p) {
            if (p > 0) {
                ASSERT_TRUE(out->open(path, parts[p], OIIO::ImageOutput::AppendSubimage)) << out->geterror();
            }
            std::vector<float> px(size_t(6 * 4 * parts[p].nchannels));
            for (size_t i = 0; i < px.size(); ++i) px[i] = float(100 * p + i);
            ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data())) << out->geterror();
        }
        ASSERT_TRUE(out->close());
    }

    GraphBuilder g;
    g.add("plate", "Read", {{"file", path}});
    Engine engine(g.build());
    EXPECT_EQ(engine.info("plate").channels,
              (std::vector<std::string>{"R", "G", "B", "Z", "diffuse.R", "diffuse.G", "diffuse.B"}));
    const ImageBuffer pixels = engine.render("plate");
    ASSERT_EQ(pixels.channels(), 7);
    for (int x = 0; x < 6; ++x) {
        const float* px = pixels.pixel(x, 2);
        const float i = float(2 * 6 + x);
        EXPECT_EQ(px[0], 3 * i);
        EXPECT_EQ(px[3], 100 + i);
        EXPECT_EQ(px[4], 200 + 3 * i);
        EXPECT_EQ(px[6], 200 + 3 * i + 2);
    }
    EXPECT_THAT(engine.stats().nodes.at("plate").notes,
                ::testing::ElementsAre(HasSubstr("part 3 'shifted' left out: its data window differs"),
                                       HasSubstr("colour space 'linear' (role scene_linear (float pixels)), kept")));
}

TEST(Read, MipMappedFileGivesItsFullResolutionLevel) {
    TempDir dir;
    FileImage plate;
    plate.spec = OIIO::ImageSpec(64, 32, 3, OIIO::TypeDesc::FLOAT);
    for (int i = 0; i < 64 * 32 * 3; ++i) plate.pixels.push_back(float(i % 97) / 8);
    OIIO::ImageBuf source(plate.spec, plate.pixels.data());
    OIIO::ImageSpec config;
    config.tile_width = config.tile_height = 16;
    ASSERT_TRUE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxTexture, source, dir.file("mip.exr"), config))
        << OIIO::geterror();
    auto in = OIIO::ImageInput::open(dir.file("mip.exr"));
    ASSERT_TRUE(in && in->seek_subimage(0, 1)) << "not MIP-mapped";
    in.reset();

    const ImageBuffer pixels = readOnce(dir.file("mip.exr"));
    ASSERT_EQ(pixels.box(), Box2i(0, 0, 64, 32));
    EXPECT_EQ(std::vector<float>(pixels.data(), pixels.data() + plate.pixels.size()), plate.pixels);
}

TEST(Write, ParametersAreCheckedWhenTheGraphIsBuilt) {
    auto buildError = [](Value::Map writeParams) -> std::string {
        GraphBuilder g;
        g.add("plate", "Constant", {{"size", Value(Value::List{4, 4})}});
        writeParams.insert(writeParams.begin(), {"in", "plate"});
        g.add("out", "Write", writeParams);
        try {
            g.build();
        } catch (const Error& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_EQ(buildError({{"file", "x.exr"}, {"bits", "half"}}), "");
    EXPECT_THAT(buildError({{"file", "x.png"}, {"bits", "half"}}), HasSubstr("PNG files hold bits 8, 16, not half"));
    EXPECT_THAT(buildError({{"file", "x.tif"}, {"bits", "half"}}), HasSubstr("TIFF files hold bits 16, 8, float, not half"));
    EXPECT_THAT(buildError({{"file", "x.exr"}, {"bits", "8"}}), HasSubstr("'bits'"));
    EXPECT_THAT(buildError({{"file", "x.jpg"}, {"bits", 16}}), HasSubstr("JPEG files hold bits 8, not 16"));
    EXPECT_THAT(buildError({{"file", "x.tga"}}), HasSubstr("supported: .exr"));
    EXPECT_THAT(buildError({{"file", "x.png"}, {"compression", "zip"}}), HasSubstr("EXR files only"));
    EXPECT_THAT(buildError({{"file", "x.exr"}, {"compression", "lzma"}}), HasSubstr("'compression'"));
    EXPECT_THAT(buildError({{"file", "x.exr"}, {"quality", 50}}), HasSubstr("JPEG files only"));
    EXPECT_THAT(buildError({{"file", "x.jpg"}, {"quality", 0}}), HasSubstr("1 to 100"));
    EXPECT_THAT(buildError({{"file", "x.exr"}, {"colorspace", "P3"}}), HasSubstr("unknown colour space 'P3'"));
}

TEST(Write, IsAPassThroughInTheGraph) {
    TempDir dir;
    writeFile(dir.file("plate.exr"), depthPlate());
    GraphBuilder g;
    g.add("plate", "Read", {{"file", dir.file("plate.exr")}});
    g.add("out", "Write", {{"in", "plate"}, {"file", dir.file("out.exr")}});
    Engine engine(g.build());
    const ImageBuffer through = engine.render("out");
    EXPECT_GT(engine.stats().nodes.at("out").tiles, 0);
    EXPECT_EQ(engine.stats().nodes.at("out").skippedTiles, engine.stats().nodes.at("out").tiles);
    EXPECT_TRUE(filmcomp::testing::sameBits(through, engine.render("plate")));
    EXPECT_FALSE(fs::exists(dir.file("out.exr")));  // only renderOutputs() writes
}

}  // namespace
