#pragma once
// Colour management shared by Read, Write and ColorSpace: the OpenColorIO config, the colour
// spaces files are assumed to be in, and colour conversions applied to the colour channels of an
// image while every other channel (alpha, depth, ...) passes untouched.
#include <filmcomp/error.h>
#include <filmcomp/image.h>
#include <filmcomp/node.h>

#include <OpenColorIO/OpenColorIO.h>

#include <string>
#include <vector>

namespace filmcomp::nodes {

namespace OCIO = OCIO_NAMESPACE;

// The config named by `ocioEnv` (the value of $OCIO) when it is set and not empty, else the one
// shipped in nodes/ocio/config.ocio. Loads and validates it on every call; throws Error saying
// which file failed and why.
OCIO::ConstConfigRcPtr loadOcioConfig(const char* ocioEnv);

// The config of this process: loadOcioConfig($OCIO), loaded once on first use (thread-safe), so
// changing $OCIO afterwards has no effect.
const OCIO::ConstConfigRcPtr& ocioConfig();

// Name of the working space every image in a graph is in: the config's scene_linear role.
std::string workingColorSpace(const OCIO::Config& config);

// The colour space `colorspace: auto` stands for: scene-linear light for float (half, float)
// pixels, sRGB for integer (8/16-bit) pixels, which are display-encoded by convention.
std::string autoColorSpace(const OCIO::Config& config, bool floatPixels);

// Throws Error naming `name` and every colour space of `config` when `name` is not one of them
// (roles and aliases count, case does not).
void requireColorSpace(const OCIO::Config& config, const std::string& name);

// Which channels hold colour: R, G, B (ImageInfo::rgb()), or the single grey channel of an image
// with fewer than three channels (never Z or film.*, which are data); empty when there is none.
// Alpha is "A" when present.
struct ColorChannels {
    std::vector<int> color;
    int alpha = -1;

    static ColorChannels of(const ImageInfo& info);
};

// A conversion between two colour spaces, built once (OCIO processors are expensive to create)
// and then applied to any number of buffers, from any number of threads at once.
class ColorTransform {
public:
    // Throws Error for unknown colour spaces (see requireColorSpace) or failed processors.
    ColorTransform(const std::string& from, const std::string& to,
                   const OCIO::ConstConfigRcPtr& config = ocioConfig());

    bool isIdentity() const { return cpu_->isNoOp(); }
    // Converts the colour channels of `pixels` in place; other channels are left alone.
    void apply(ImageBuffer& pixels, const ColorChannels& channels) const;

private:
    OCIO::ConstCPUProcessorRcPtr cpu_;
};

// Associated (premultiplied) alpha is filmcomp's convention, as in EXR; some files (PNG) store
// colour unassociated. Both are no-ops without an alpha channel; unpremultiply leaves pixels with
// alpha <= 0 as they are since their colour cannot be recovered.
void premultiply(ImageBuffer& pixels, const ColorChannels& channels);
void unpremultiply(ImageBuffer& pixels, const ColorChannels& channels);

// Runs `make()` and re-throws its Error as pointing at parameter `name` of the node, so that
// messages from helpers that know nothing of scene files still carry the file:line:column.
template <typename Make>
auto atParam(const NodeParams& params, const std::string& name, Make&& make) -> decltype(make()) {
    try {
        return make();
    } catch (const Error& e) {
        params.fail(name, e.message());
    }
}

}  // namespace filmcomp::nodes
