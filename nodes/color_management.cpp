#include "nodes/color_management.h"

#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <dlfcn.h>
#include <filesystem>
#include <map>
#include <mutex>
#include <sstream>

namespace filmcomp::nodes {
namespace {

namespace fs = std::filesystem;

// OCIO configs do not remember the file they came from, and messages must name it: every config
// loadOcioConfig() makes is recorded here. Configs live as long as the process in practice.
std::mutex labelsMutex;
std::map<const OCIO::Config*, std::string>& configFiles() {
    static std::map<const OCIO::Config*, std::string> files;
    return files;
}

std::string configLabel(const OCIO::Config& config) {
    std::lock_guard<std::mutex> lock(labelsMutex);
    const auto it = configFiles().find(&config);
    if (it == configFiles().end()) return "the OpenColorIO config";
    return it->second.empty() ? "filmcomp's built-in OpenColorIO config" : "the OpenColorIO config '" + it->second + "'";
}

fs::path programDirectory() {
    std::error_code error;
    const fs::path program = fs::read_symlink("/proc/self/exe", error);
    return error ? fs::path() : program.parent_path();
}

// The module (program or shared library) this code was linked into.
fs::path moduleDirectory() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&shippedConfigCandidates), &info) == 0 || info.dli_fname == nullptr)
        return {};
    std::error_code error;
    const fs::path module = fs::canonical(info.dli_fname, error);
    return error ? fs::path() : module.parent_path();
}

// --- Probing conversions ------------------------------------------------------------------------

using Rgb = std::array<float, 3>;

Rgb applied(const OCIO::ConstCPUProcessorRcPtr& cpu, Rgb rgb) {
    cpu->applyRGB(rgb.data());
    return rgb;
}

bool near(const Rgb& a, const Rgb& b) {
    for (size_t c = 0; c < 3; ++c)
        if (std::fabs(a[c] - b[c]) > 1e-4f * std::max(1.0f, std::fabs(b[c]))) return false;
    return true;
}

Rgb sum(const Rgb& a, const Rgb& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Rgb scaled(const Rgb& a, float s) { return {a[0] * s, a[1] * s, a[2] * s}; }

// --- Gamuts -------------------------------------------------------------------------------------

using Matrix = std::array<std::array<double, 3>, 3>;
using Vector = std::array<double, 3>;

Matrix multiply(const Matrix& a, const Matrix& b) {
    Matrix m{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
    return m;
}

Vector multiply(const Matrix& a, const Vector& v) {
    Vector r{};
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) r[i] += a[i][k] * v[k];
    return r;
}

Matrix inverse(const Matrix& m) {
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    Matrix r{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            // Cofactor of (j, i) over the determinant.
            const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
            r[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
        }
    return r;
}

Vector xyzOf(double x, double y) { return {x / y, 1.0, (1.0 - x - y) / y}; }

// A published RGB gamut: red, green, blue and white as CIE xy.
struct Gamut {
    std::array<float, 8> xy;

    // RGB -> XYZ, white at Y = 1 (SMPTE RP 177's normalised primary matrix).
    Matrix toXyz() const {
        Matrix primaries{};
        for (int c = 0; c < 3; ++c) {
            const Vector p = xyzOf(xy[size_t(2 * c)], xy[size_t(2 * c + 1)]);
            for (int r = 0; r < 3; ++r) primaries[r][c] = p[r];
        }
        const Vector scale = multiply(inverse(primaries), xyzOf(xy[6], xy[7]));
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) primaries[r][c] *= scale[c];
        return primaries;
    }
    Vector white() const { return xyzOf(xy[6], xy[7]); }
};

// Bradford chromatic adaptation from white `from` to white `to` (XYZ), as the configs' matrices
// between gamuts of different whites use.
Matrix bradford(const Vector& from, const Vector& to) {
    const Matrix cone = {{{0.8951, 0.2664, -0.1614}, {-0.7502, 1.7135, 0.0367}, {0.0389, -0.0685, 1.0296}}};
    const Vector a = multiply(cone, from), b = multiply(cone, to);
    const Matrix gain = {{{b[0] / a[0], 0, 0}, {0, b[1] / a[1], 0}, {0, 0, b[2] / a[2]}}};
    return multiply(inverse(cone), multiply(gain, cone));
}

// ITU-R BT.709, SMPTE EG 432-1 (P3-D65), ITU-R BT.2020, SMPTE ST 2065-1 (AP0), S-2014-004 (AP1).
const std::vector<Gamut>& publishedGamuts() {
    static const std::vector<Gamut> gamuts = {
        {{0.64f, 0.33f, 0.30f, 0.60f, 0.15f, 0.06f, 0.3127f, 0.3290f}},
        {{0.680f, 0.320f, 0.265f, 0.690f, 0.150f, 0.060f, 0.3127f, 0.3290f}},
        {{0.708f, 0.292f, 0.170f, 0.797f, 0.131f, 0.046f, 0.3127f, 0.3290f}},
        {{0.7347f, 0.2653f, 0.0f, 1.0f, 0.0001f, -0.0770f, 0.32168f, 0.33767f}},
        {{0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f}},
    };
    return gamuts;
}

const Gamut& ap0() { return publishedGamuts()[3]; }

}  // namespace

// --- The config ---------------------------------------------------------------------------------

std::vector<std::string> shippedConfigCandidates() {
    std::vector<std::string> candidates;
    const fs::path config = fs::path("share") / "filmcomp" / "ocio" / "config.ocio";
    const fs::path module = moduleDirectory();
    for (const fs::path& prefix : {programDirectory() / "..", module / "..", module / ".." / ".." / ".."}) {
        if (prefix.parent_path().empty()) continue;
        const std::string candidate = (prefix / config).lexically_normal().string();
        if (std::find(candidates.begin(), candidates.end(), candidate) == candidates.end())
            candidates.push_back(candidate);
    }
    return candidates;
}

OcioConfigFile findOcioConfig(const char* ocioEnv) {
    if (ocioEnv != nullptr && *ocioEnv != '\0') return {ocioEnv, true};
    for (const std::string& candidate : shippedConfigCandidates()) {
        std::error_code error;
        if (fs::is_regular_file(candidate, error)) return {candidate, false};
    }
    return {};
}

OCIO::ConstConfigRcPtr loadOcioConfig(const char* ocioEnv) {
    const OcioConfigFile file = findOcioConfig(ocioEnv);
    try {
        std::istringstream builtIn(builtInConfigText());
        OCIO::ConstConfigRcPtr config = file.path.empty() ? OCIO::Config::CreateFromStream(builtIn)
                                                          : OCIO::Config::CreateFromFile(file.path.c_str());
        config->validate();
        std::lock_guard<std::mutex> lock(labelsMutex);
        configFiles()[config.get()] = file.path;
        return config;
    } catch (const OCIO::Exception& e) {
        throw Error((file.path.empty() ? std::string("cannot load filmcomp's built-in OpenColorIO config")
                                       : "cannot load the OpenColorIO config '" + file.path + "'") +
                    (file.fromEnvironment ? " named by $OCIO" : "") + ": " + e.what());
    }
}

const OCIO::ConstConfigRcPtr& ocioConfig() {
    // A function-local static is initialised once even when threads race to it; if loading
    // throws, the next call tries again and reports the same error.
    static const OCIO::ConstConfigRcPtr config = loadOcioConfig(std::getenv("OCIO"));
    return config;
}

const std::string& ocioConfigPath() {
    static const std::string path = [] {
        const OCIO::Config* config = ocioConfig().get();
        std::lock_guard<std::mutex> lock(labelsMutex);
        return configFiles().at(config);
    }();
    return path;
}

// --- Colour spaces ------------------------------------------------------------------------------

std::string requireColorSpace(const OCIO::Config& config, const std::string& name) {
    if (OCIO::ConstColorSpaceRcPtr space = config.getColorSpace(name.c_str())) return space->getName();
    std::vector<std::string> known;
    for (int i = 0; i < config.getNumColorSpaces(); ++i) known.push_back(config.getColorSpaceNameByIndex(i));
    throw Error("unknown colour space '" + name + "' in " + configLabel(config) + " (known: " + OIIO::Strutil::join(known, ", ") + ")");
}

OCIO::ConstCPUProcessorRcPtr colorSpaceProcessor(const OCIO::Config& config, const std::string& from,
                                                 const std::string& to) {
    try {
        return config.getProcessor(from.c_str(), to.c_str())->getDefaultCPUProcessor();
    } catch (const OCIO::Exception& e) {
        throw Error("cannot convert colour space '" + from + "' to '" + to + "' with " + configLabel(config) + ": " +
                    e.what());
    }
}

bool isDataColorSpace(const OCIO::Config& config, const std::string& name) {
    const OCIO::ConstColorSpaceRcPtr space = config.getColorSpace(name.c_str());
    return space && space->isData();
}

bool isLinearColorSpace(const OCIO::Config& config, const std::string& name) {
    if (isDataColorSpace(config, name)) return false;
    const OCIO::ConstCPUProcessorRcPtr cpu = colorSpaceProcessor(config, requireColorSpace(config, name), workingColorSpace(config));
    if (cpu->isNoOp()) return true;
    // A linear map sends 0 to 0, sums to sums and scales to scales. The samples are unequal in
    // R, G, B (so a matrix is exercised), span toe to highlights, and a transfer curve or log
    // fails at least one of the checks by far more than float rounding.
    const Rgb a = {0.18f, 0.5f, 0.9f}, b = {0.7f, 0.05f, 0.3f};
    const Rgb fa = applied(cpu, a), fb = applied(cpu, b);
    return near(applied(cpu, {0, 0, 0}), {0, 0, 0}) && near(applied(cpu, sum(a, b)), sum(fa, fb)) &&
           near(applied(cpu, scaled(a, 8)), scaled(fa, 8)) && near(applied(cpu, scaled(b, 0.01f)), scaled(fb, 0.01f));
}

std::string workingColorSpace(const OCIO::Config& config) {
    OCIO::ConstColorSpaceRcPtr space = config.getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!space) throw Error(configLabel(config) + " has no scene_linear role (the working space)");
    return space->getName();
}

std::string displayReferredColorSpace(const OCIO::Config& config) {
    const std::vector<std::string> roles = {OCIO::ROLE_MATTE_PAINT, OCIO::ROLE_TEXTURE_PAINT, OCIO::ROLE_COLOR_PICKING};
    for (const std::string& role : roles) {
        const OCIO::ConstColorSpaceRcPtr space = config.getColorSpace(role.c_str());
        if (space && !space->isData() && !isLinearColorSpace(config, space->getName())) return space->getName();
    }
    throw Error(configLabel(config) + " names no display-referred colour space for integer files: none of its roles " +
                OIIO::Strutil::join(roles, ", ") + " is a non-linear colour space; name the file's colour space with colorspace:");
}

// --- Images -------------------------------------------------------------------------------------

std::string colorSpaceOf(const ImageInfo& info, const OCIO::Config& config) {
    const auto tag = info.metadata.find(kColorSpaceKey);
    return tag == info.metadata.end() ? workingColorSpace(config) : tag->second;
}

// --- Files --------------------------------------------------------------------------------------

namespace {

// Chromaticities name primaries, not a colour space: the first linear space of the config with
// these primaries and white, the working space first. Spaces the config cannot build (a LUT file
// missing) are passed over: they are not what the file names.
std::optional<std::string> spaceWithChromaticities(const OCIO::Config& config, const std::array<float, 8>& xy) {
    std::vector<std::string> candidates = {workingColorSpace(config)};
    for (int i = 0; i < config.getNumColorSpaces(); ++i) candidates.push_back(config.getColorSpaceNameByIndex(i));
    for (const std::string& name : candidates) {
        std::optional<std::array<float, 8>> known;
        try {
            known = knownChromaticities(config, name);
        } catch (const Error&) {
            continue;
        }
        bool same = known.has_value();
        for (size_t i = 0; same && i < xy.size(); ++i) same = std::fabs((*known)[i] - xy[i]) < 1e-3f;
        if (same) return name;
    }
    return std::nullopt;
}

}  // namespace

FileColorSpace fileColorSpace(const OCIO::Config& config, const OIIO::ImageSpec& spec, const std::string& path,
                              const std::string& formatName) {
    // OIIO 2.4 reports every EXR as "Linear" whatever it holds: only filmcomp's own attribute
    // is the file speaking there.
    const std::string stored = spec.get_string_attribute(kExrColorSpaceAttribute);
    const std::string oiioTag = formatName == "openexr" ? "" : spec.get_string_attribute(kColorSpaceKey);
    for (const auto& [tag, reason] : {std::pair{stored, std::string("its ") + kExrColorSpaceAttribute + " attribute"},
                                      std::pair{oiioTag, std::string("its ") + kColorSpaceKey + " tag"}})
        if (!tag.empty() && config.getColorSpace(tag.c_str())) return {requireColorSpace(config, tag), reason};
    std::array<float, 8> xy{};
    if (spec.getattribute("chromaticities", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 8), xy.data()))
        if (std::optional<std::string> space = spaceWithChromaticities(config, xy))
            return {*space, "its chromaticities"};
    // OIIO's generic names for what a file says (a PNG's gAMA 1.0 or sRGB chunk, Radiance HDR).
    const std::string generic = OIIO::Strutil::lower(oiioTag);
    if (generic == "linear") return {workingColorSpace(config), "its oiio:ColorSpace tag '" + oiioTag + "' (role scene_linear)"};
    if (generic == "srgb")
        return {displayReferredColorSpace(config), "its oiio:ColorSpace tag '" + oiioTag + "' (the display-referred role)"};
    if (!config.filepathOnlyMatchesDefaultRule(path.c_str())) {
        size_t rule = 0;
        const std::string name = config.getColorSpaceFromFilepath(path.c_str(), rule);
        return {requireColorSpace(config, name), std::string("file rule '") + config.getFileRules()->getName(rule) + "'"};
    }
    bool floatPixels = spec.format.is_floating_point();
    for (OIIO::TypeDesc type : spec.channelformats) floatPixels = floatPixels || type.is_floating_point();
    if (floatPixels) return {workingColorSpace(config), "role scene_linear (float pixels)"};
    return {displayReferredColorSpace(config), "the display-referred role (integer pixels)"};
}

std::string graphColorSpace(const OCIO::Config& config, const std::string& imageSpace) {
    return isDataColorSpace(config, imageSpace) || isLinearColorSpace(config, imageSpace) ? imageSpace
                                                                                          : workingColorSpace(config);
}

std::string autoWriteColorSpace(const OCIO::Config& config, const ImageInfo& image, bool integerFile,
                                bool namesColorSpace) {
    const std::string space = colorSpaceOf(image, config);
    if (!isLinearColorSpace(config, space)) return space;  // data, or already encoded
    if (!integerFile) return namesColorSpace ? space : workingColorSpace(config);
    const auto decodedFrom = image.metadata.find(kDecodedFromKey);
    if (namesColorSpace && decodedFrom != image.metadata.end()) return decodedFrom->second;
    return displayReferredColorSpace(config);
}

std::optional<std::array<float, 8>> knownChromaticities(const OCIO::Config& config, const std::string& name) {
    const OCIO::ConstColorSpaceRcPtr interchange = config.getColorSpace(OCIO::ROLE_INTERCHANGE_SCENE);
    if (!interchange || !isLinearColorSpace(config, name)) return std::nullopt;
    // The conversion to ACES2065-1 of unit R, G, B gives the columns of the space's matrix to
    // AP0, hence to XYZ under the ACES white; a published gamut matches when its own matrix,
    // adapted to that white, is the same.
    const OCIO::ConstCPUProcessorRcPtr cpu = colorSpaceProcessor(config, requireColorSpace(config, name), interchange->getName());
    Matrix toAp0{};
    for (int c = 0; c < 3; ++c) {
        Rgb unit{};
        unit[size_t(c)] = 1;
        const Rgb column = applied(cpu, unit);
        for (int r = 0; r < 3; ++r) toAp0[r][c] = column[size_t(r)];
    }
    const Matrix measured = multiply(ap0().toXyz(), toAp0);
    for (const Gamut& gamut : publishedGamuts()) {
        const Matrix expected = multiply(bradford(gamut.white(), ap0().white()), gamut.toXyz());
        double worst = 0;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(expected[r][c] - measured[r][c]));
        // Configs round their matrices to 4-10 digits and may adapt with CAT02 instead of
        // Bradford (1e-3 apart); the nearest two published gamuts differ by more than 0.02.
        if (worst < 3e-3) return gamut.xy;
    }
    return std::nullopt;
}

// --- Displays -----------------------------------------------------------------------------------

DisplayView resolveDisplayView(const OCIO::Config& config, const DisplayView& asked) {
    DisplayView resolved;
    std::vector<std::string> displays;
    for (int i = 0; i < config.getNumDisplays(); ++i) displays.push_back(config.getDisplay(i));
    const std::string display = asked.display.empty() ? config.getDefaultDisplay() : asked.display;
    for (const std::string& known : displays)
        if (OIIO::Strutil::iequals(known, display)) resolved.display = known;
    if (resolved.display.empty())
        throw Error("unknown display '" + display + "' in " + configLabel(config) + " (known: " + OIIO::Strutil::join(displays, ", ") + ")");
    std::vector<std::string> views;
    for (int i = 0; i < config.getNumViews(resolved.display.c_str()); ++i)
        views.push_back(config.getView(resolved.display.c_str(), i));
    const std::string view = asked.view.empty() ? config.getDefaultView(resolved.display.c_str()) : asked.view;
    for (const std::string& known : views)
        if (OIIO::Strutil::iequals(known, view)) resolved.view = known;
    if (resolved.view.empty())
        throw Error("unknown view '" + view + "' of display '" + resolved.display + "' in " + configLabel(config) +
                    " (known: " + OIIO::Strutil::join(views, ", ") + ")");
    return resolved;
}

std::string displayViewColorSpace(const OCIO::Config& config, const DisplayView& resolved) {
    const std::string name = config.getDisplayViewColorSpaceName(resolved.display.c_str(), resolved.view.c_str());
    // Shared views may name their colour space "<USE_DISPLAY_NAME>": the display's namesake.
    return config.getColorSpace(name.c_str()) ? requireColorSpace(config, name) : requireColorSpace(config, resolved.display);
}

}  // namespace filmcomp::nodes
