#include "nodes/in_memory.h"

#include <cstring>
#include <set>

namespace filmcomp::nodes {

namespace {

// FNV-1a over the pixels' bytes, eight at a time: the image's identity in the cache, so the same
// pixels handed in again (a new graph, another Engine) reuse their tiles, and changed pixels
// never meet tiles of the old ones.
uint64_t digest(const MemoryImage& image) {
    uint64_t h = 14695981039346656037ull;
    auto mix = [&h](uint64_t word) {
        h ^= word;
        h *= 1099511628211ull;
    };
    const Box2i& box = image.pixels.box();
    for (int v : {box.x0, box.y0, box.x1, box.y1, image.pixels.channels()}) mix(uint64_t(uint32_t(v)));
    const auto* bytes = reinterpret_cast<const unsigned char*>(image.pixels.data());
    const size_t size = image.pixels.bytes();
    size_t i = 0;
    for (; i + 8 <= size; i += 8) {
        uint64_t word;
        std::memcpy(&word, bytes + i, 8);
        mix(word);
    }
    for (; i < size; ++i) mix(bytes[i]);
    for (const std::string& name : image.channels) {
        for (unsigned char c : name) mix(c);
        mix(0x100);
    }
    for (const auto& [key, value] : image.metadata) {
        for (unsigned char c : key + '\0' + value) mix(c);
        mix(0x100);
    }
    return h;
}

class InMemory final : public Node {
public:
    explicit InMemory(const NodeParams& p) : Node(p.decl()), image_(p.decl().image) {
        if (!image_)
            fail("no image was handed in: an InMemory node gets its pixels from the program embedding filmcomp "
                 "(C++ Graph::withImage, Python Graph.with_image), never from a scene file");
        const ImageBuffer& pixels = image_->pixels;
        if (pixels.box().empty()) fail("the image handed in has no pixels");
        if (int(image_->channels.size()) != pixels.channels())
            fail("the image handed in has " + std::to_string(pixels.channels()) + " channels but " +
                 std::to_string(image_->channels.size()) + " channel names");
        std::set<std::string> seen;
        for (const std::string& name : image_->channels) {
            if (name.empty()) fail("the image handed in has a channel without a name");
            if (!seen.insert(name).second) fail("the image handed in names channel '" + name + "' twice");
        }
        identity_ = "memory " + std::to_string(digest(*image_));
    }
    std::vector<std::string> inputSlots() const override { return {}; }
    ImageInfo info(const std::vector<const ImageInfo*>&) const override {
        const Box2i& data = image_->pixels.box();
        return {image_->format.empty() ? data : image_->format, data, image_->channels, image_->metadata};
    }
    std::string renderIdentity(const RenderSettings& /*settings*/) const override { return identity_; }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override { ctx.output().copyFrom(image_->pixels); }

private:
    std::shared_ptr<const MemoryImage> image_;
    std::string identity_;
};

}  // namespace

NodeType inMemoryNodeType() {
    return {"InMemory",
            "An image held in memory by the program embedding filmcomp (a numpy array in Python): "
            "Graph::withImage / Graph.with_image puts one in, or replaces a Read with one.",
            {},
            [](const NodeParams& p) { return std::make_unique<InMemory>(p); }};
}

}  // namespace filmcomp::nodes
