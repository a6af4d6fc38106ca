#include "nodes/checkerboard.h"

#include "nodes/pointwise.h"

namespace filmcomp::nodes {

namespace {

class Checkerboard final : public Node {
public:
    explicit Checkerboard(const NodeParams& p)
        : Node(p.decl()),
          frame_(frameSize(p)),
          square_(p.integer("square")),
          colorA_(rgbaParam(p, "color_a", 1.0)),
          colorB_(rgbaParam(p, "color_b", 1.0)) {}
    std::vector<std::string> inputSlots() const override { return {}; }
    ImageInfo info(const std::vector<const ImageInfo*>&) const override {
        return {frame_, frame_, {"R", "G", "B", "A"}, {}};
    }
    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        ImageBuffer& out = ctx.output();
        const Box2i& b = ctx.tile();
        for (int y = b.y0; y < b.y1; ++y)
            for (int x = b.x0; x < b.x1; ++x) {
                const bool odd = ((x / square_) + (y / square_)) % 2 != 0;
                const auto& color = odd ? colorB_ : colorA_;
                float* px = out.pixel(x, y);
                for (int c = 0; c < 4; ++c) px[c] = float(color[size_t(c)]);
            }
    }

private:
    Box2i frame_;
    int square_;
    std::array<double, 4> colorA_, colorB_;
};

}  // namespace

NodeType checkerboardNodeType() {
    return {"Checkerboard",
            "Alternating squares of two colours.",
            {frameSizeSpec(),
             ParamSpec::integer("square", 64, "side of one square").atLeast(1, "px"),
             ParamSpec::any("color_a", 0.18, "colour of the square at the origin"),
             ParamSpec::any("color_b", 0.8, "colour of the other squares")},
            [](const NodeParams& p) { return std::make_unique<Checkerboard>(p); }};
}

}  // namespace filmcomp::nodes
