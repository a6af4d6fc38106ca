#include "nodes/merge.h"

#include <algorithm>

namespace filmcomp::nodes {

namespace {

enum class MergeOp { Over, Plus, Multiply };

class Merge final : public Node {
public:
    explicit Merge(const NodeDecl& decl) : Node(decl) {
        NodeParams p(decl);
        const std::string op = p.choice("operation", {"over", "plus", "multiply"}, "over");
        op_ = op == "over" ? MergeOp::Over : op == "plus" ? MergeOp::Plus : MergeOp::Multiply;
    }
    std::vector<std::string> inputSlots() const override { return {"in", "b"}; }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        ImageInfo out = *in[1];  // B sets the frame, as the background plate does in comp
        out.channels = in[0]->channels;
        for (const std::string& c : in[1]->channels)
            if (!in[0]->hasChannel(c)) out.channels.push_back(c);
        out.dataWindow = unite(in[0]->dataWindow, in[1]->dataWindow);
        return out;
    }

    void compute(TileContext& ctx) const override {
        const ImageInfo& infoA = ctx.inputInfo(0);
        const ImageInfo& infoB = ctx.inputInfo(1);
        const ImageBuffer a = ctx.input(0, ctx.tile());
        const ImageBuffer b = ctx.input(1, ctx.tile());
        ImageBuffer& out = ctx.output();
        const auto& channels = ctx.outputInfo().channels;
        std::vector<int> fromA, fromB;
        for (const std::string& c : channels) {
            fromA.push_back(infoA.channelIndex(c));
            fromB.push_back(infoB.channelIndex(c));
        }
        const int alphaA = infoA.channelIndex("A");
        const Box2i& tile = ctx.tile();
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const float* pa = a.pixel(x, y);
                const float* pb = b.pixel(x, y);
                float* po = out.pixel(x, y);
                // Without an alpha channel A is opaque wherever it is defined.
                const float coverA = alphaA >= 0 ? pa[alphaA] : (infoA.dataWindow.contains(x, y) ? 1.f : 0.f);
                for (size_t c = 0; c < channels.size(); ++c) {
                    const float va = fromA[c] >= 0 ? pa[fromA[c]] : 0.f;
                    const float vb = fromB[c] >= 0 ? pb[fromB[c]] : 0.f;
                    switch (op_) {
                        case MergeOp::Over: po[c] = va + vb * (1.f - coverA); break;
                        case MergeOp::Plus: po[c] = va + vb; break;
                        case MergeOp::Multiply: po[c] = va * vb; break;
                    }
                }
            }
    }

private:
    MergeOp op_ = MergeOp::Over;
};

}  // namespace

NodeType mergeNodeType() {
    return {"Merge",
            "Combines A (in) with B (b). over: A + B * (1 - A.alpha); plus: A + B; multiply: A * B. "
            "The result has B's frame, A's channels then B's others, and the union of data windows.",
            {{"in", ParamKind::Input, "", "A: the foreground", true},
             {"b", ParamKind::Input, "", "B: the background", true},
             {"operation", ParamKind::Enum, "over", "over | plus | multiply", false, {"over", "plus", "multiply"}}},
            [](const NodeDecl& d) { return std::make_unique<Merge>(d); }};
}

}  // namespace filmcomp::nodes
