#include "nodes/constant.h"

#include "nodes/pointwise.h"

namespace filmcomp::nodes {

namespace {

class Constant final : public Node {
public:
    explicit Constant(const NodeParams& p) : Node(p.decl()), color_(rgbaParam(p, "color", 1.0)), frame_(frameSize(p)) {}
    std::vector<std::string> inputSlots() const override { return {}; }
    ImageInfo info(const std::vector<const ImageInfo*>&) const override {
        return {frame_, frame_, {"R", "G", "B", "A"}, {}};
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        ImageBuffer& out = ctx.output();
        float* px = out.data();
        for (size_t i = 0; i < out.pixelCount(); ++i)
            for (int c = 0; c < 4; ++c) px[i * 4 + size_t(c)] = float(color_[size_t(c)]);
    }

private:
    std::array<double, 4> color_;
    Box2i frame_;
};

}  // namespace

NodeType constantNodeType() {
    return {"Constant",
            "A flat colour.",
            {ParamSpec::any("color", Value::List{0, 0, 0, 1},
                            "R, G, B or R, G, B, A (one number = grey; A 1 unless given)"),
             frameSizeSpec()},
            [](const NodeParams& p) { return std::make_unique<Constant>(p); }};
}

}  // namespace filmcomp::nodes
