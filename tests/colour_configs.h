#pragma once
// Helpers for tests/test_colour_configs.cpp: OpenColorIO configs written by the test (an
// ACES-style studio config and a minimal one), the reference answers OpenColorIO itself gives
// for them (never numbers computed by filmcomp), and image files written and read with
// OpenImageIO so the command line can be checked from the outside.
#include "tests/cli_harness.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/wait.h>

namespace filmcomp::testing::colour {

namespace OCIO = OCIO_NAMESPACE;

// --- 3x3 matrices, from chromaticities ------------------------------------------------------
// The ACES-style config's matrices are derived here from the published primaries and white
// points (the way SMPTE RP 177 and the ACES documents derive theirs), then checked against the
// published values in the test, so the config is a faithful one and not made-up numbers.

using Mat3 = std::array<double, 9>;  // row-major

inline Mat3 multiply(const Mat3& a, const Mat3& b) {
    Mat3 m{};
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k) m[size_t(r * 3 + c)] += a[size_t(r * 3 + k)] * b[size_t(k * 3 + c)];
    return m;
}

inline Mat3 invert(const Mat3& m) {
    const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7], i = m[8];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    return {(e * i - f * h) / det, (c * h - b * i) / det, (b * f - c * e) / det,
            (f * g - d * i) / det, (a * i - c * g) / det, (c * d - a * f) / det,
            (d * h - e * g) / det, (b * g - a * h) / det, (a * e - b * d) / det};
}

inline std::array<double, 3> transformVector(const Mat3& m, const std::array<double, 3>& v) {
    return {m[0] * v[0] + m[1] * v[1] + m[2] * v[2], m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
            m[6] * v[0] + m[7] * v[1] + m[8] * v[2]};
}

struct Chromaticities {
    double rx, ry, gx, gy, bx, by, wx, wy;
};
// ITU-R BT.709 primaries, D65 white.
constexpr Chromaticities kRec709{0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290};
// SMPTE ST 2065-1 (ACES AP0) and S-2014-004 (ACEScg AP1), ACES white.
constexpr Chromaticities kAp0{0.7347, 0.2653, 0.0, 1.0, 0.0001, -0.0770, 0.32168, 0.33767};
constexpr Chromaticities kAp1{0.713, 0.293, 0.165, 0.830, 0.128, 0.044, 0.32168, 0.33767};

inline std::array<double, 3> xyzOf(double x, double y) { return {x / y, 1.0, (1 - x - y) / y}; }

// RGB -> CIE XYZ (white -> Y = 1).
inline Mat3 rgbToXyz(const Chromaticities& p) {
    const auto r = xyzOf(p.rx, p.ry), g = xyzOf(p.gx, p.gy), b = xyzOf(p.bx, p.by);
    const Mat3 primaries{r[0], g[0], b[0], r[1], g[1], b[1], r[2], g[2], b[2]};
    const auto s = transformVector(invert(primaries), xyzOf(p.wx, p.wy));
    Mat3 m = primaries;
    for (int row = 0; row < 3; ++row)
        for (int c = 0; c < 3; ++c) m[size_t(row * 3 + c)] *= s[size_t(c)];
    return m;
}

// Bradford chromatic adaptation (Lam 1985, as used by the ACES and OCIO reference configs).
inline Mat3 bradford(double fromX, double fromY, double toX, double toY) {
    const Mat3 cone{0.8951, 0.2664, -0.1614, -0.7502, 1.7135, 0.0367, 0.0389, -0.0685, 1.0296};
    const auto src = transformVector(cone, xyzOf(fromX, fromY)), dst = transformVector(cone, xyzOf(toX, toY));
    const Mat3 scale{dst[0] / src[0], 0, 0, 0, dst[1] / src[1], 0, 0, 0, dst[2] / src[2]};
    return multiply(invert(cone), multiply(scale, cone));
}

// Linear RGB in `from` -> linear RGB in `to`, adapting the white with Bradford when they differ.
inline Mat3 rgbToRgb(const Chromaticities& from, const Chromaticities& to) {
    Mat3 m = rgbToXyz(from);
    if (from.wx != to.wx || from.wy != to.wy) m = multiply(bradford(from.wx, from.wy, to.wx, to.wy), m);
    return multiply(invert(rgbToXyz(to)), m);
}

inline Mat3 scaled(Mat3 m, double s) {
    for (double& v : m) v *= s;
    return m;
}

// An OCIO MatrixTransform's 4x4 `matrix:` list.
inline std::string matrixYaml(const Mat3& m) {
    std::ostringstream s;
    s.precision(12);
    s << "[";
    for (int r = 0; r < 3; ++r) s << m[size_t(r * 3)] << ", " << m[size_t(r * 3 + 1)] << ", " << m[size_t(r * 3 + 2)] << ", 0, ";
    s << "0, 0, 0, 1]";
    return s.str();
}

// --- The configs ------------------------------------------------------------------------------

// An ACES-style config in the spirit of the ACES 1.x OCIO configs: reference space ACES2065-1,
// "Family - Name" spelling, no colour space called "sRGB" or "linear" (so nothing can work by
// accident of a name filmcomp's own config uses). `rolesSkipLinear` maps matte_paint to a linear
// space (as Blender does), so the display-referred role must skip it and take texture_paint.
struct AcesConfigOptions {
    bool rolesSkipLinear = false;
};

inline std::string acesConfigText(const AcesConfigOptions& options = {}) {
    const Mat3 rec709ToAp0 = rgbToRgb(kRec709, kAp0);
    const Mat3 ap1ToAp0 = rgbToRgb(kAp1, kAp0);
    const Mat3 ap0ToRec709 = invert(rec709ToAp0);
    // ACEScct (S-2016-001): log2-based, linear toe below 2^-7.
    const std::string acescct =
        "!<LogCameraTransform> {base: 2, log_side_slope: 0.0570776255707763, log_side_offset: 0.554794520547945, "
        "lin_side_break: 0.0078125, direction: inverse}";
    const std::string srgbCurve = "!<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055}";
    const std::string srgbEncode = "!<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}";
    std::ostringstream c;
    c << "ocio_profile_version: 2\n"
         "description: filmcomp test - an ACES-style studio config\n"
         "search_path: \"\"\n"
         "strictparsing: true\n"
         "luma: [0.2126, 0.7152, 0.0722]\n"
         "roles:\n"
         "  aces_interchange: ACES - ACES2065-1\n"
         "  default: ACES - ACES2065-1\n"
         "  scene_linear: ACES - ACEScg\n"
         "  compositing_log: ACES - ACEScct\n"
         "  color_timing: ACES - ACEScct\n"
         "  data: Utility - Raw\n";
    if (options.rolesSkipLinear)
        c << "  matte_paint: Utility - Linear - Rec.709\n"
             "  texture_paint: ACES - ACEScct\n"
             "  color_picking: Utility - sRGB - Texture\n";
    else
        c << "  matte_paint: Utility - sRGB - Texture\n"
             "  texture_paint: ACES - ACEScct\n"
             "  color_picking: Utility - sRGB - Texture\n";
    c << "file_rules:\n"
         "  - !<Rule> {name: Log plates, pattern: \"*_acescct\", extension: tif, colorspace: ACES - ACEScct}\n"
         "  - !<Rule> {name: Default, colorspace: default}\n"
         "displays:\n"
         "  sRGB:\n"
         "    - !<View> {name: ACES, colorspace: Output - sRGB}\n"
         "    - !<View> {name: Film, view_transform: Film, display_colorspace: Display - sRGB}\n"
         "    - !<View> {name: Raw, colorspace: Utility - Raw}\n"
         "active_displays: []\n"
         "active_views: []\n"
         // The display reference space here is display-linear Rec.709; Film is a simple tone
         // curve (a gain and a power) so its view differs from every plain colour conversion.
         "view_transforms:\n"
         "  - !<ViewTransform>\n"
         "    name: Film\n"
         "    from_scene_reference: !<GroupTransform>\n"
         "      children:\n"
         "        - !<MatrixTransform> {matrix: "
      << matrixYaml(scaled(ap0ToRec709, 0.8))
      << "}\n"
         "        - !<ExponentTransform> {value: [0.9, 0.9, 0.9, 1]}\n"
         "display_colorspaces:\n"
         "  - !<ColorSpace>\n"
         "    name: Display - sRGB\n"
         "    family: Display\n"
         "    isdata: false\n"
         "    from_display_reference: "
      << srgbEncode
      << "\n"
         "colorspaces:\n"
         "  - !<ColorSpace>\n"
         "    name: ACES - ACES2065-1\n"
         "    family: ACES\n"
         "    isdata: false\n"
         "  - !<ColorSpace>\n"
         "    name: ACES - ACEScg\n"
         "    family: ACES\n"
         "    isdata: false\n"
         "    to_scene_reference: !<MatrixTransform> {matrix: "
      << matrixYaml(ap1ToAp0)
      << "}\n"
         "  - !<ColorSpace>\n"
         "    name: ACES - ACEScct\n"
         "    family: ACES\n"
         "    isdata: false\n"
         "    to_scene_reference: !<GroupTransform>\n"
         "      children:\n"
         "        - "
      << acescct
      << "\n"
         "        - !<MatrixTransform> {matrix: "
      << matrixYaml(ap1ToAp0)
      << "}\n"
         "  - !<ColorSpace>\n"
         "    name: Utility - Linear - Rec.709\n"
         "    family: Utility\n"
         "    isdata: false\n"
         "    to_scene_reference: !<MatrixTransform> {matrix: "
      << matrixYaml(rec709ToAp0)
      << "}\n"
         "  - !<ColorSpace>\n"
         "    name: Utility - sRGB - Texture\n"
         "    family: Utility\n"
         "    isdata: false\n"
         "    to_scene_reference: !<GroupTransform>\n"
         "      children:\n"
         "        - "
      << srgbCurve
      << "\n"
         "        - !<MatrixTransform> {matrix: "
      << matrixYaml(rec709ToAp0)
      << "}\n"
         // A display encoding with its own exposure (2/3), so it is not the texture space.
         "  - !<ColorSpace>\n"
         "    name: Output - sRGB\n"
         "    family: Output\n"
         "    isdata: false\n"
         "    from_scene_reference: !<GroupTransform>\n"
         "      children:\n"
         "        - !<MatrixTransform> {matrix: "
      << matrixYaml(scaled(ap0ToRec709, 1.0 / 1.5))
      << "}\n"
         "        - "
      << srgbEncode
      << "\n"
         "  - !<ColorSpace>\n"
         "    name: Utility - Raw\n"
         "    family: Utility\n"
         "    isdata: true\n";
    return c.str();
}

// The least a config can be: a scene_linear role, a data space, one display with one view. No
// display-referred role at all, so integer files need an explicit colour space.
inline std::string minimalConfigText() {
    return "ocio_profile_version: 2\n"
           "roles:\n"
           "  default: scene\n"
           "  scene_linear: scene\n"
           "  data: non-color\n"
           "file_rules:\n"
           "  - !<Rule> {name: Default, colorspace: default}\n"
           "displays:\n"
           "  monitor:\n"
           "    - !<View> {name: Plain, colorspace: scene}\n"
           "colorspaces:\n"
           "  - !<ColorSpace> {name: scene, isdata: false}\n"
           "  - !<ColorSpace> {name: non-color, isdata: true}\n";
}

inline void writeText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

// --- What OpenColorIO says --------------------------------------------------------------------

inline OCIO::ConstConfigRcPtr loadConfig(const std::string& path) {
    OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(path.c_str());
    config->validate();
    return config;
}

// Applies `processor` to interleaved RGB (3 values a pixel), one pixel at a time with applyRGB.
inline std::vector<float> applyProcessor(const OCIO::ConstProcessorRcPtr& processor, std::vector<float> rgb) {
    const OCIO::ConstCPUProcessorRcPtr cpu = processor->getDefaultCPUProcessor();
    for (size_t i = 0; i + 2 < rgb.size(); i += 3) cpu->applyRGB(&rgb[i]);
    return rgb;
}

inline std::vector<float> ocioConvert(const std::string& configPath, const std::string& from, const std::string& to,
                                      const std::vector<float>& rgb) {
    const auto config = loadConfig(configPath);
    return applyProcessor(config->getProcessor(from.c_str(), to.c_str()), rgb);
}

inline std::vector<float> ocioDisplayView(const std::string& configPath, const std::string& from,
                                          const std::string& display, const std::string& view,
                                          const std::vector<float>& rgb) {
    const auto config = loadConfig(configPath);
    OCIO::DisplayViewTransformRcPtr t = OCIO::DisplayViewTransform::Create();
    t->setSrc(from.c_str());
    t->setDisplay(display.c_str());
    t->setView(view.c_str());
    return applyProcessor(config->getProcessor(t), rgb);
}

// --- Image files ------------------------------------------------------------------------------

struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;  // interleaved; integer files normalised to [0, 1] by OIIO
    OIIO::ImageSpec spec;
    std::string attribute(const std::string& name) const { return spec.get_string_attribute(name); }
};

inline Image readImage(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw std::runtime_error("cannot open " + path + ": " + OIIO::geterror());
    Image image;
    image.spec = in->spec();
    image.width = image.spec.width;
    image.height = image.spec.height;
    image.channels = image.spec.nchannels;
    image.pixels.resize(size_t(image.width) * size_t(image.height) * size_t(image.channels));
    if (!in->read_image(0, 0, 0, image.channels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
        throw std::runtime_error("cannot read " + path + ": " + in->geterror());
    return image;
}

// Writes RGB pixels with OIIO. `format` FLOAT/HALF takes `values` as they are; UINT8/UINT16
// takes integer codes in `values` (exact, so no rounding question arises). `attributes` go into
// the spec as strings (e.g. oiio:ColorSpace, which OIIO's PNG writer stores).
inline void writeImage(const std::string& path, int width, int height, OIIO::TypeDesc format,
                       const std::vector<float>& values, const std::map<std::string, std::string>& attributes = {}) {
    OIIO::ImageSpec spec(width, height, 3, format);
    for (const auto& [name, value] : attributes) spec.attribute(name, value);
    auto out = OIIO::ImageOutput::create(path);
    if (!out || !out->open(path, spec)) throw std::runtime_error("cannot create " + path + ": " + OIIO::geterror());
    bool ok = false;
    if (format == OIIO::TypeDesc::UINT8) {
        std::vector<uint8_t> codes(values.begin(), values.end());
        ok = out->write_image(OIIO::TypeDesc::UINT8, codes.data());
    } else if (format == OIIO::TypeDesc::UINT16) {
        std::vector<uint16_t> codes(values.begin(), values.end());
        ok = out->write_image(OIIO::TypeDesc::UINT16, codes.data());
    } else {
        ok = out->write_image(OIIO::TypeDesc::FLOAT, values.data());
    }
    if (!ok || !out->close()) throw std::runtime_error("cannot write " + path + ": " + out->geterror());
}


}  // namespace filmcomp::testing::colour
