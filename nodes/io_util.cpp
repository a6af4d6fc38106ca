#include "nodes/io_util.h"

#include <algorithm>
#include <cstdlib>

namespace filmcomp::nodes {

OCIO::ConstConfigRcPtr loadOcioConfig(const char* ocioEnv) {
    const bool fromEnv = ocioEnv != nullptr && *ocioEnv != '\0';
    const std::string path = fromEnv ? ocioEnv : FILMCOMP_DEFAULT_OCIO_CONFIG;
    try {
        OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromFile(path.c_str());
        config->validate();
        return config;
    } catch (const OCIO::Exception& e) {
        throw Error("cannot load the OpenColorIO config '" + path + "'" +
                    (fromEnv ? " named by $OCIO" : "") + ": " + e.what());
    }
}

const OCIO::ConstConfigRcPtr& ocioConfig() {
    // A function-local static is initialised once even when threads race to it; if loading
    // throws, the next call tries again and reports the same error.
    static const OCIO::ConstConfigRcPtr config = loadOcioConfig(std::getenv("OCIO"));
    return config;
}

std::string workingColorSpace(const OCIO::Config& config) {
    OCIO::ConstColorSpaceRcPtr space = config.getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!space) throw Error("the OpenColorIO config has no scene_linear role (the working space)");
    return space->getName();
}

std::string autoColorSpace(const OCIO::Config& config, bool floatPixels) {
    return floatPixels ? workingColorSpace(config) : "sRGB";
}

void requireColorSpace(const OCIO::Config& config, const std::string& name) {
    if (config.getColorSpace(name.c_str())) return;
    std::string known;
    for (int i = 0; i < config.getNumColorSpaces(); ++i)
        known += (i ? ", " : "") + std::string(config.getColorSpaceNameByIndex(i));
    throw Error("unknown colour space '" + name + "' (known: " + known + ")");
}

ColorChannels ColorChannels::of(const ImageInfo& info) {
    ColorChannels channels;
    channels.alpha = info.channelIndex("A");
    const ImageInfo::Rgb rgb = info.rgb();
    if (rgb.valid()) {
        channels.color = {rgb.r, rgb.g, rgb.b};
    } else {
        // A greyscale file (one luminance channel, maybe with alpha) still needs its transfer
        // curve decoded, or 8-bit grey PNGs would enter the graph display-encoded. Depth (Z) and
        // film-space weights are data, never grey: as for ImageInfo::rgb().
        auto isData = [](const std::string& name) { return name == "Z" || name.rfind("film.", 0) == 0; };
        for (int c = 0; c < int(info.channels.size()); ++c)
            if (c != channels.alpha && !isData(info.channels[size_t(c)])) {
                channels.color = {c};
                break;
            }
    }
    return channels;
}

ColorTransform::ColorTransform(const std::string& from, const std::string& to,
                               const OCIO::ConstConfigRcPtr& config) {
    requireColorSpace(*config, from);
    requireColorSpace(*config, to);
    try {
        cpu_ = config->getProcessor(from.c_str(), to.c_str())->getDefaultCPUProcessor();
    } catch (const OCIO::Exception& e) {
        throw Error("cannot convert colour space '" + from + "' to '" + to + "': " + e.what());
    }
}

void ColorTransform::apply(ImageBuffer& pixels, const ColorChannels& channels) const {
    if (isIdentity() || channels.color.empty()) return;
    // OCIO wants the three colour components of a pixel side by side, but ours sit at any
    // channel index among others (A, Z, ...), so convert through a small packed batch: it stays
    // in cache and keeps the per-call overhead of OCIO negligible. A grey channel goes in as
    // (y, y, y) and comes back from R; the shipped transforms keep grey grey.
    constexpr size_t batchPixels = 1024;
    float rgb[batchPixels * 3];
    const size_t stride = size_t(pixels.channels());
    const size_t total = pixels.pixelCount();
    const std::vector<int>& color = channels.color;
    for (size_t first = 0; first < total; first += batchPixels) {
        const size_t count = std::min(batchPixels, total - first);
        float* base = pixels.data() + first * stride;
        for (size_t i = 0; i < count; ++i)
            for (size_t k = 0; k < 3; ++k)
                rgb[i * 3 + k] = base[i * stride + size_t(color[k % color.size()])];
        OCIO::PackedImageDesc desc(rgb, long(count), 1, 3);
        cpu_->apply(desc);
        for (size_t i = 0; i < count; ++i)
            for (size_t k = 0; k < color.size(); ++k)
                base[i * stride + size_t(color[k])] = rgb[i * 3 + k];
    }
}

namespace {

template <typename Scale>
void scaleColorByAlpha(ImageBuffer& pixels, const ColorChannels& channels, Scale scale) {
    if (channels.alpha < 0) return;
    const size_t stride = size_t(pixels.channels());
    float* pixel = pixels.data();
    for (size_t i = 0; i < pixels.pixelCount(); ++i, pixel += stride)
        for (int c : channels.color) pixel[c] = scale(pixel[c], pixel[channels.alpha]);
}

}  // namespace

void premultiply(ImageBuffer& pixels, const ColorChannels& channels) {
    scaleColorByAlpha(pixels, channels, [](float v, float a) { return v * a; });
}

void unpremultiply(ImageBuffer& pixels, const ColorChannels& channels) {
    scaleColorByAlpha(pixels, channels, [](float v, float a) { return a > 0 ? v / a : v; });
}

}  // namespace filmcomp::nodes
