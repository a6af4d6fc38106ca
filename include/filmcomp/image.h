#pragma once
// What flows along graph edges: whole-image facts (ImageInfo) and pixel rectangles (ImageBuffer).
#include <filmcomp/api.h>
#include <filmcomp/box.h>

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace filmcomp {

struct FILMCOMP_API ImageInfo {
    Box2i format;      // display window: the frame the artist sees
    Box2i dataWindow;  // where pixels are defined; outside it every channel reads 0
    std::vector<std::string> channels;
    // Free-form facts that travel with the image, e.g. "film.curve" (how ToFilmSpace encoded it)
    // or "oiio:ColorSpace". Part of the node hash through the parameters that produced them.
    std::map<std::string, std::string> metadata;

    int channelIndex(const std::string& name) const;  // -1 when absent
    bool hasChannel(const std::string& name) const { return channelIndex(name) >= 0; }
    // Index of the R, G, B channels: by name, else the first three channels; -1 each when the
    // image has fewer than three channels and no such names.
    struct Rgb { int r = -1, g = -1, b = -1; bool valid() const { return r >= 0; } };
    Rgb rgb() const;
    // Depth (Z) and film-space weights (film.*) are data: never colour, never grey.
    static bool isDataChannel(const std::string& name);
};

namespace detail {
// Pixel memory: large buffers on transparent huge pages where the kernel offers them on request
// (nodes/kernels/pixel_memory.cpp says why).
struct FILMCOMP_API PixelMemory {
    static constexpr size_t kAlignment = 64;  // a cache line
    static void* allocate(size_t bytes);  // kAlignment-aligned; throws std::bad_alloc
    static void deallocate(void* p) noexcept;
};
template <class T>
struct PixelAllocator {
    using value_type = T;
    PixelAllocator() = default;
    template <class U>
    PixelAllocator(const PixelAllocator<U>&) noexcept {}
    T* allocate(size_t n) { return static_cast<T*>(PixelMemory::allocate(n * sizeof(T))); }
    void deallocate(T* p, size_t) noexcept { PixelMemory::deallocate(p); }
    template <class U>
    bool operator==(const PixelAllocator<U>&) const noexcept { return true; }
    template <class U>
    bool operator!=(const PixelAllocator<U>&) const noexcept { return false; }
};
}  // namespace detail

// Interleaved float pixels over a box: value (x, y, c) is at ((y - box.y0) * width + x - box.x0)
// * channels + c. Interleaved because film space works on all channels of a pixel together.
class FILMCOMP_API ImageBuffer {
public:
    ImageBuffer() = default;
    ImageBuffer(const Box2i& box, int channels);  // zero-filled

    const Box2i& box() const { return box_; }
    int channels() const { return channels_; }
    size_t pixelCount() const { return size_t(box_.area()); }
    size_t bytes() const { return pixels_.size() * sizeof(float); }

    float* pixel(int x, int y) { return pixels_.data() + offset(x, y); }
    const float* pixel(int x, int y) const { return pixels_.data() + offset(x, y); }
    float* row(int y) { return pixel(box_.x0, y); }
    const float* row(int y) const { return pixel(box_.x0, y); }
    float* data() { return pixels_.data(); }
    const float* data() const { return pixels_.data(); }

    // Copies the overlap of `src` (same channel count) into this buffer.
    void copyFrom(const ImageBuffer& src);

private:
    size_t offset(int x, int y) const {
        return (size_t(y - box_.y0) * size_t(box_.width()) + size_t(x - box_.x0)) * size_t(channels_);
    }
    Box2i box_;
    int channels_ = 0;
    std::vector<float, detail::PixelAllocator<float>> pixels_;
};

// An image the embedding program holds in memory and hands to a graph as a source (an InMemory
// node: GraphBuilder::addImage, Graph::withImage), instead of a file. The pixels cover
// pixels.box(), which is the data window; `info.format` is the display window (the data window
// when left empty). Values go in as they are, NaN and Inf included: the ops that do numeric work
// replace them, as they do for a file's.
struct FILMCOMP_API MemoryImage {
    ImageBuffer pixels;
    std::vector<std::string> channels;  // one name per channel of `pixels`, e.g. R, G, B, Z
    Box2i format;
    // Facts the image carries, e.g. {"oiio:ColorSpace", "ACEScg"}; none = scene_linear.
    std::map<std::string, std::string> metadata;
};

}  // namespace filmcomp
