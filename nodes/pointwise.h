#pragma once
// Shared plumbing of nodes that map each input pixel to one output pixel with the same channels.
#include <filmcomp/node.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

namespace filmcomp::nodes {

// Computes `out = f(in)` pixel by pixel over the tile; `f(const float* in, float* out)` sees all
// channels of one pixel.
template <class PixelFn>
void computePointwise(TileContext& ctx, PixelFn f) {
    const ImageBuffer& in = ctx.inputTile(0);
    ImageBuffer& out = ctx.output();
    const int nch = out.channels();
    const size_t count = out.pixelCount();
    const float* src = in.data();
    float* dst = out.data();
    for (size_t i = 0; i < count; ++i) f(src + i * size_t(nch), dst + i * size_t(nch));
}

// Runs `check()` and re-throws its Error as `node`'s, with the node's id and location.
template <class Check>
void asNodeError(const Node& node, Check check) {
    try {
        check();
    } catch (const Error& e) {
        node.fail(e.message());
    }
}

// A list of per-channel values given as one number (all of R, G, B) or 3 (R, G, B) or 4 (R, G,
// B, A) numbers; the result always has 4 entries, alpha `alphaDefault` unless given.
std::array<double, 4> rgbaParam(const NodeParams& params, const std::string& name, double alphaDefault);

// The `channels` parameter of nodes that treat each channel on its own (Grade, Clamp, Invert,
// Premult): `rgb`, `rgba`, `alpha`, `all` (every channel but data: Z and film.* are graded only
// when named) or a list of channel names. Per-channel parameters give one number, or one per
// *slot* of the selection: R, G, B for rgb, R, G, B, A for rgba, the names' order for a list.
class ChannelSelection {
public:
    static ParamSpec spec(const std::string& byDefault);
    explicit ChannelSelection(const NodeParams& params);

    // One selected channel of an image: its index and the slot its per-channel values are at.
    struct Channel {
        int index;
        size_t slot;
    };
    // The channels of `image` selected; throws Error naming what `image` lacks, with `purpose`
    // (e.g. "to grade") in the message.
    std::vector<Channel> of(const ImageInfo& image, const std::string& purpose) const;
    // A per-channel parameter: `slots()` values (one number given stands for every slot).
    std::vector<double> values(const NodeParams& params, const std::string& name) const;
    size_t slots() const;

private:
    enum class Kind { Rgb, Rgba, Alpha, All, Names };
    Kind kind_ = Kind::Rgb;
    std::vector<std::string> names_;
};

// A node whose output value of a channel depends only on that channel's input value (Grade,
// Clamp, Invert): the selection is checked against the input in info() and resolved once per
// render in prepare(); computeSelected() maps each selected value, other channels pass through.
class PerChannelNode : public Node {
public:
    // `purpose` ends the message for a missing channel: "the input has no A channel to invert".
    PerChannelNode(const NodeParams& params, std::string purpose);

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override;
    PlanPtr prepare(PrepareContext& ctx) const override;

protected:
    const ChannelSelection& selection() const { return selection_; }
    const std::string& purpose() const { return purpose_; }
    const std::vector<ChannelSelection::Channel>& selected(const Plan& plan) const;
    // out = in, then `f(double value, size_t slot)` on every selected value, in double.
    template <class ValueFn>
    void computeSelected(TileContext& ctx, const Plan& plan, ValueFn f) const {
        const std::vector<ChannelSelection::Channel>& channels = selected(plan);
        const int nch = int(ctx.outputInfo().channels.size());
        computePointwise(ctx, [&](const float* in, float* out) {
            std::copy(in, in + nch, out);
            for (const ChannelSelection::Channel& c : channels) out[c.index] = float(f(double(in[c.index]), c.slot));
        });
    }

private:
    ChannelSelection selection_;
    std::string purpose_;
};

// R, G, B of an image (ImageInfo::rgb), or an Error naming the channels it has, with `purpose`.
ImageInfo::Rgb requireRgb(const ImageInfo& image, const std::string& purpose);

// Where a node mixing the colour of each pixel (Saturation, ColorMatrix, CDL) finds it.
struct RgbaIndices {
    int index[4] = {-1, -1, -1, -1};  // R, G, B, A; A -1 when not needed
};

// A node whose output R, G, B (and A) of a pixel depend on that pixel's R, G, B (and A): the
// input must have R, G, B (and A when `withAlpha`), checked in info(), resolved in prepare().
class RgbNode : public Node {
public:
    RgbNode(const NodeParams& params, std::string purpose, bool withAlpha);

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override;
    PlanPtr prepare(PrepareContext& ctx) const override;

protected:
    const RgbaIndices& indices(const Plan& plan) const;
    // out = in, then `f(double (&v)[4])` changes R, G, B (and A) of each pixel in place, in double.
    template <class PixelFn>
    void computeRgb(TileContext& ctx, const Plan& plan, PixelFn f) const {
        const RgbaIndices& at = indices(plan);
        const int nch = int(ctx.outputInfo().channels.size());
        const int n = withAlpha_ ? 4 : 3;
        computePointwise(ctx, [&](const float* in, float* out) {
            std::copy(in, in + nch, out);
            double v[4] = {0, 0, 0, 0};
            for (int k = 0; k < n; ++k) v[k] = in[at.index[k]];
            f(v);
            for (int k = 0; k < n; ++k) out[at.index[k]] = float(v[k]);
        });
    }

private:
    RgbaIndices resolve(const ImageInfo& image) const;
    std::string purpose_;
    bool withAlpha_;
};

// The `size: [width, height]` of generator nodes: its spec, and its value checked against absurd
// sizes.
ParamSpec frameSizeSpec();
Box2i frameSize(const NodeParams& params);

}  // namespace filmcomp::nodes
