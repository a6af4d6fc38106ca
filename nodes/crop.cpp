#include "nodes/crop.h"

#include "nodes/pointwise.h"

#include <cmath>

namespace filmcomp::nodes {

namespace {

class Crop final : public Node {
public:
    explicit Crop(const NodeParams& p) : Node(p.decl()) {
        std::vector<double> b = p.numbers("box");
        if (b.size() != 4) p.fail("box", "expected [x0, y0, x1, y1] in pixels (y down, x1/y1 excluded)");
        for (double v : b) {
            if (v != std::floor(v)) p.fail("box", "expected whole pixel coordinates");
            if (std::fabs(v) > 1 << 20) p.fail("box", "pixel coordinates must lie within +-1048576");
        }
        box_ = {int(b[0]), int(b[1]), int(b[2]), int(b[3])};
        if (box_.empty()) p.fail("box", "is empty (x1 <= x0 or y1 <= y0)");
        reformat_ = p.boolean("reformat");
    }
    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        ImageInfo out = *in[0];
        out.dataWindow = intersect(in[0]->dataWindow, box_);
        if (reformat_) out.format = box_;
        return out;
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        const int nch = ctx.output().channels();
        computePointwise(ctx, [nch](const float* in, float* out) { std::copy(in, in + nch, out); });
    }

private:
    Box2i box_;
    bool reformat_;
};

}  // namespace

NodeType cropNodeType() {
    return {"Crop",
            "Keeps the pixels inside a box; with reformat the box also becomes the frame.",
            {ParamSpec::input("in", "input image"),
             ParamSpec::list("box", {}, "[x0, y0, x1, y1] pixels, y down, x1/y1 excluded").require(),
             ParamSpec::boolean("reformat", false, "make the box the new display window")},
            [](const NodeParams& p) { return std::make_unique<Crop>(p); }};
}

}  // namespace filmcomp::nodes
