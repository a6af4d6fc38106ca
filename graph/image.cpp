#include <filmcomp/image.h>

#include <algorithm>
#include <cstring>

namespace filmcomp {

int ImageInfo::channelIndex(const std::string& name) const {
    auto it = std::find(channels.begin(), channels.end(), name);
    return it == channels.end() ? -1 : int(it - channels.begin());
}

ImageInfo::Rgb ImageInfo::rgb() const {
    Rgb named{channelIndex("R"), channelIndex("G"), channelIndex("B")};
    if (named.r >= 0 && named.g >= 0 && named.b >= 0) return named;
    if (channels.size() >= 3 && named.r < 0 && named.g < 0 && named.b < 0) {
        // No channel is called R, G or B (a file with channels "0", "1", "2", say): the first
        // three are colour, unless one of them is alpha or data.
        bool plain = true;
        for (int c = 0; c < 3; ++c)
            if (channels[c] == "A" || isDataChannel(channels[c])) plain = false;
        if (plain) return {0, 1, 2};
    }
    return {};
}

bool ImageInfo::isDataChannel(const std::string& name) { return name == "Z" || name.rfind("film.", 0) == 0; }

ImageBuffer::ImageBuffer(const Box2i& box, int channels)
    : box_(box.empty() ? Box2i{} : box),
      channels_(channels),
      pixels_(size_t(box_.area()) * size_t(channels), 0.0f) {}

void ImageBuffer::copyFrom(const ImageBuffer& src) {
    const Box2i overlap = intersect(box_, src.box());
    if (overlap.empty()) return;
    const size_t rowFloats = size_t(overlap.width()) * size_t(channels_);
    for (int y = overlap.y0; y < overlap.y1; ++y)
        std::memcpy(pixel(overlap.x0, y), src.pixel(overlap.x0, y), rowFloats * sizeof(float));
}

}  // namespace filmcomp
