#include "nodes/checkerboard.h"

#include "nodes/pointwise.h"

namespace filmcomp::nodes {

namespace {

class Checkerboard final : public Node {
public:
    explicit Checkerboard(const NodeDecl& decl) : Node(decl) {
        NodeParams p(decl);
        frame_ = sizeParam(p, "size", 1920, 1080);
        square_ = p.integer("square", 64);
        if (square_ < 1) p.fail("square", "must be at least 1 pixel");
        colorA_ = rgbaParam(p, "color_a", 0.18, 1.0);
        colorB_ = rgbaParam(p, "color_b", 0.8, 1.0);
    }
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
    int square_ = 64;
    std::array<double, 4> colorA_{}, colorB_{};
};

}  // namespace

NodeType checkerboardNodeType() {
    return {"Checkerboard",
            "Alternating squares of two colours.",
            {{"size", ParamKind::List, "[1920, 1080]", "frame width and height in pixels"},
             {"square", ParamKind::Integer, "64", "side of one square in pixels"},
             {"color_a", ParamKind::Any, "0.18", "colour of the square at the origin"},
             {"color_b", ParamKind::Any, "0.8", "colour of the other squares"}},
            [](const NodeDecl& d) { return std::make_unique<Checkerboard>(d); }};
}

}  // namespace filmcomp::nodes
