#pragma once
// Shared plumbing of the hard-case tests (docs/hard_cases.md): plates written as float EXR, the
// film-space chain ToFilmSpace -> OP -> FromFilmSpace around any exposure-space op, and checks
// that every test needs (finite, bit-identical, stain footprints).
#include "tests/image_files.h"
#include "tests/test_util.h"

#include "nodes/kernels/aperture.h"
#include "nodes/kernels/stain.h"

#include <cmath>
#include <cstring>
#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace filmcomp::hardcases {

using filmcomp::testing::isolatedOptions;
using filmcomp::testing::sameBits;
using filmcomp::testing::sceneFromText;
using filmcomp::testing::TempDir;
using filmcomp::testing::writeExr;

using PixelFn = std::function<float(int x, int y, int c)>;

// Writes a float EXR plate and returns its path.
inline std::string plate(const TempDir& dir, const std::string& name, int width, int height,
                         const std::vector<std::string>& channels, const PixelFn& value) {
    const std::string path = dir.file(name);
    writeExr(path, width, height, channels, value);
    return path;
}

// An exposure-space op as a YAML flow-map fragment (without id and in), e.g.
// "type: Defocus, size: 21".
struct Op {
    std::string name;    // for messages
    std::string params;  // "type: ..., ..."
};

// The three ops of the scatter core at a comparable reach (`size` px across).
inline std::vector<Op> scatterOps(int size) {
    const std::string s = std::to_string(size);
    return {{"Defocus", "type: Defocus, size: " + s},
            {"MotionBlur", "type: MotionBlur, length: " + s + ", angle: 30"},
            // threshold 1: only pixels brighter than film.L = 1 emit.
            {"Flare", "type: Flare, threshold: 1, length: " + std::to_string(size / 2) + ", streaks: 6"}};
}

// plate (Read) -> film (ToFilmSpace) -> op -> out (FromFilmSpace), and the same op straight on the
// plate as `plain` (the ordinary-image path of the scatter core).
inline Scene filmScene(const std::string& platePath, const Op& op, const std::string& toFilmParams = "",
                       const std::string& settings = "") {
    std::string yaml = "filmcomp: 1\n" + settings + "nodes:\n";
    yaml += "  - {id: plate, type: Read, file: '" + platePath + "'}\n";
    yaml += "  - {id: film, type: ToFilmSpace, in: plate" + (toFilmParams.empty() ? "" : ", " + toFilmParams) + "}\n";
    yaml += "  - {id: op, in: film, " + op.params + "}\n";
    yaml += "  - {id: out, type: FromFilmSpace, in: op}\n";
    yaml += "  - {id: plain, in: plate, " + op.params + "}\n";
    return sceneFromText(yaml);
}

inline ImageBuffer render(const Scene& scene, const std::string& id, int threads = 0, int tileSize = 128) {
    return filmcomp::testing::renderNode(scene, id, threads, tileSize);
}

inline bool allFinite(const ImageBuffer& b) {
    for (size_t i = 0; i < b.pixelCount() * size_t(b.channels()); ++i)
        if (!std::isfinite(b.data()[i])) return false;
    return true;
}

// The same for the first `channels` channels of every pixel (colour, not Z, which is data and
// passes through NaN or Inf as it came).
inline bool allFiniteColour(const ImageBuffer& b, int channels = 3) {
    for (size_t i = 0; i < b.pixelCount(); ++i)
        for (int c = 0; c < channels; ++c)
            if (!std::isfinite(b.data()[i * size_t(b.channels()) + size_t(c)])) return false;
    return true;
}

inline bool sameFloatBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline bool samePixelBits(const ImageBuffer& a, const ImageBuffer& b, int x, int y) {
    return std::memcmp(a.pixel(x, y), b.pixel(x, y), sizeof(float) * size_t(a.channels())) == 0;
}

// The offsets (dx, dy) a stain covers.
inline std::set<std::pair<int, int>> footprint(const kernels::Stain& stain) {
    std::set<std::pair<int, int>> out;
    for (const kernels::Span& s : stain.spans)
        for (int x = s.x0; x < s.x1; ++x) out.insert({x, s.dy});
    return out;
}

// The point reflection a thin lens applies in front of the focus plane (defocus.cpp flipAll).
inline std::set<std::pair<int, int>> reflected(const std::set<std::pair<int, int>>& offsets) {
    std::set<std::pair<int, int>> out;
    for (const auto& [dx, dy] : offsets) out.insert({-dx, -dy});
    return out;
}

inline kernels::ApertureShape polygon(int blades, double rotation = 0, double roundness = 0) {
    return kernels::ApertureShape::fromBezier(kernels::polygonAperture(blades, rotation, roundness));
}

// The default Defocus aperture (6 blades, rotation 0) rasterised at `diameter`.
inline kernels::Stain defocusStain(double diameter) { return kernels::rasterizeStain(polygon(6), diameter); }

// Offsets from (cx, cy) of the pixels of channel c that are not exactly 0, within +-radius.
inline std::set<std::pair<int, int>> litAround(const ImageBuffer& b, int cx, int cy, int radius, int c = 0) {
    std::set<std::pair<int, int>> out;
    for (int y = cy - radius; y <= cy + radius; ++y)
        for (int x = cx - radius; x <= cx + radius; ++x)
            if (b.box().contains(x, y) && b.pixel(x, y)[c] != 0.f) out.insert({x - cx, y - cy});
    return out;
}

inline double relativeError(double value, double expected) {
    if (expected == 0) return std::fabs(value);
    return std::fabs(value - expected) / std::fabs(expected);
}

}  // namespace filmcomp::hardcases
