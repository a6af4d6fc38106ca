#include "nodes/merge.h"

#include "nodes/color_transform.h"
#include "nodes/merge_ops.h"

#include <optional>

namespace filmcomp::nodes {

namespace {

class Merge final : public Node {
public:
    explicit Merge(const NodeParams& p)
        : Node(p.decl()), op_(mergeOperation(p.string("operation"))), bbox_(bboxRule(p, "A", "B")) {}
    std::vector<std::string> inputSlots() const override { return {"in", "b"}; }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        ImageInfo out = *in[1];  // B sets the frame, as the background plate does in comp
        out.channels = in[0]->channels;
        for (const std::string& c : in[1]->channels)
            if (!in[0]->hasChannel(c)) out.channels.push_back(c);
        out.dataWindow = resultWindow(bbox_, in[0]->dataWindow, in[1]->dataWindow);
        const ColorSpaces spaces = colorSpaces(*in[0], *in[1]);
        if (spaces.a != spaces.b && (isDataColorSpace(*ocioConfig(), spaces.a) || isDataColorSpace(*ocioConfig(), spaces.b)))
            fail("A is in colour space '" + spaces.a + "' and B in '" + spaces.b +
                 "', and data is not merged with colour; convert one with a ColorSpace node");
        out.metadata[kColorSpaceKey] = spaces.a;
        // The result is in A's space, so it was decoded as A was (if at all).
        const auto decodedFrom = in[0]->metadata.find(kDecodedFromKey);
        if (decodedFrom == in[0]->metadata.end()) out.metadata.erase(kDecodedFromKey);
        else out.metadata[kDecodedFromKey] = decodedFrom->second;
        return out;
    }

    // B is brought into A's colour space, as a comp brings every plate into one working space.
    struct Conversion : Plan {
        std::optional<ColorTransform> bToA;  // empty when A and B share a space
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        const ColorSpaces spaces = colorSpaces(ctx.inputInfo(0), ctx.inputInfo(1));
        auto plan = std::make_shared<Conversion>();
        if (spaces.a != spaces.b) plan->bToA.emplace(spaces.b, spaces.a);
        return plan;
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        const std::optional<ColorTransform>& bToA = planAs<Conversion>(plan).bToA;
        const ImageInfo& infoA = ctx.inputInfo(0);
        const ImageInfo& infoB = ctx.inputInfo(1);
        const ImageBuffer& a = ctx.inputTile(0);
        ImageBuffer b = ctx.input(1, ctx.tile());
        if (bToA) bToA->apply(b, ColorChannels::of(infoB));
        ImageBuffer& out = ctx.output();
        const auto& channels = ctx.outputInfo().channels;
        std::vector<int> fromA, fromB;
        for (const std::string& c : channels) {
            fromA.push_back(infoA.channelIndex(c));
            fromB.push_back(infoB.channelIndex(c));
        }
        const int alphaA = infoA.channelIndex("A");
        const int alphaB = infoB.channelIndex("A");
        const int alphaOut = ctx.outputInfo().channelIndex("A");
        const Box2i& tile = ctx.tile();
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const float* pa = a.pixel(x, y);
                const float* pb = b.pixel(x, y);
                float* po = out.pixel(x, y);
                // Without an alpha channel A is opaque wherever it is defined (its alpha is 1
                // there, also as a channel of the result) and B is transparent.
                const float coverA = alphaA >= 0 ? pa[alphaA] : (infoA.dataWindow.contains(x, y) ? 1.f : 0.f);
                const float coverB = alphaB >= 0 ? pb[alphaB] : 0.f;
                for (size_t c = 0; c < channels.size(); ++c) {
                    const float va = int(c) == alphaOut ? coverA : fromA[c] >= 0 ? pa[fromA[c]] : 0.f;
                    const float vb = fromB[c] >= 0 ? pb[fromB[c]] : 0.f;
                    po[c] = mergeValue(op_, va, vb, coverA, coverB);
                }
            }
    }

private:
    struct ColorSpaces {
        std::string a, b;
    };
    static ColorSpaces colorSpaces(const ImageInfo& a, const ImageInfo& b) {
        const OCIO::Config& config = *ocioConfig();
        return {requireColorSpace(config, colorSpaceOf(a, config)), requireColorSpace(config, colorSpaceOf(b, config))};
    }

    MergeOperation op_;
    DataWindowRule bbox_;
};

}  // namespace

NodeType mergeNodeType() {
    return {"Merge",
            "Combines A (in) with B (b), premultiplied, by one of Nuke's operations (formulas in "
            "docs/merge.md; A, B a channel's values, a, b the alphas): over A+B(1-a), under A(1-b)+B, "
            "plus A+B, multiply AB, screen, in Ab, out A(1-b), mask Ba, stencil B(1-a), ... The "
            "formula applies to every channel, alpha included. The result has B's frame, A's channels "
            "then B's others, and the data window `bbox` says. B in another colour space than A is "
            "converted to A's, and the result is in A's; merging data (raw) with colour is an error. "
            "A channel one input lacks is 0 there; A without alpha is opaque inside its data window, "
            "B without alpha transparent, as in Nuke.",
            {ParamSpec::input("in", "A: the foreground"),
             ParamSpec::input("b", "B: the background"),
             ParamSpec::choice("operation", mergeOperationNames(), "over", "how A and B combine (docs/merge.md)"),
             bboxSpec("A", "B")},
            [](const NodeParams& p) { return std::make_unique<Merge>(p); }};
}

}  // namespace filmcomp::nodes
