#pragma once
// Writes float EXR test inputs with OpenImageIO, so tests can feed exact pixels through Read.
#include <OpenImageIO/imagebuf.h>

#include <functional>
#include <string>
#include <vector>

namespace filmcomp::testing {

inline void writeExr(const std::string& path, int width, int height, const std::vector<std::string>& channels,
                     const std::function<float(int x, int y, int c)>& value) {
    OIIO::ImageSpec spec(width, height, int(channels.size()), OIIO::TypeDesc::FLOAT);
    spec.channelnames = channels;
    spec.alpha_channel = -1;
    for (size_t c = 0; c < channels.size(); ++c)
        if (channels[c] == "A") spec.alpha_channel = int(c);
    spec.z_channel = -1;
    OIIO::ImageBuf buf(spec);
    std::vector<float> px(size_t(width) * size_t(height) * channels.size());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < int(channels.size()); ++c)
                px[(size_t(y) * size_t(width) + size_t(x)) * channels.size() + size_t(c)] = value(x, y, c);
    buf.set_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, int(channels.size())), OIIO::TypeDesc::FLOAT, px.data());
    if (!buf.write(path)) throw std::runtime_error("cannot write test image " + path + ": " + buf.geterror());
}

}  // namespace filmcomp::testing
