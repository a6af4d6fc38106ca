#pragma once
// Shared plumbing of nodes that map each input pixel to one output pixel with the same channels.
#include <filmcomp/node.h>

#include <array>

namespace filmcomp::nodes {

// Computes `out = f(in)` pixel by pixel over the tile; `f(const float* in, float* out)` sees all
// channels of one pixel.
template <class PixelFn>
void computePointwise(TileContext& ctx, PixelFn f) {
    const ImageBuffer in = ctx.input(0, ctx.tile());
    ImageBuffer& out = ctx.output();
    const int nch = out.channels();
    const size_t count = out.pixelCount();
    const float* src = in.data();
    float* dst = out.data();
    for (size_t i = 0; i < count; ++i) f(src + i * size_t(nch), dst + i * size_t(nch));
}

// A list of per-channel values given as one number (all of R, G, B) or 3 (R, G, B) or 4 (R, G,
// B, A) numbers; the result always has 4 entries, alpha `alphaDefault` unless given.
std::array<double, 4> rgbaParam(const NodeParams& params, const std::string& name, double alphaDefault);

// The `size: [width, height]` of generator nodes: its spec, and its value checked against absurd
// sizes.
ParamSpec frameSizeSpec();
Box2i frameSize(const NodeParams& params);

}  // namespace filmcomp::nodes
