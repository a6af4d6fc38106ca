#include "nodes/color_space.h"

#include "nodes/io_util.h"

#include <memory>

namespace filmcomp::nodes {
namespace {

class ColorSpaceNode final : public Node {
public:
    explicit ColorSpaceNode(const NodeDecl& decl)
        : Node(decl), to_(NodeParams(decl).string("to", "")), transform_(makeTransform(decl)) {}

    ImageInfo info(const std::vector<const ImageInfo*>& inputs) const override {
        ImageInfo info = *inputs[0];
        info.metadata["oiio:ColorSpace"] = to_;
        return info;
    }

    void compute(TileContext& ctx) const override {
        const ColorChannels channels = ColorChannels::of(ctx.outputInfo());
        if (transform_.isIdentity() || channels.color.empty()) {
            ctx.forwardInput(0);
            return;
        }
        ImageBuffer& out = ctx.output();
        out.copyFrom(ctx.input(0, ctx.tile()));
        transform_.apply(out, channels);
    }

private:
    // Both names are checked before the processor is built so the error points at the
    // parameter that is wrong.
    static ColorTransform makeTransform(const NodeDecl& decl) {
        const NodeParams params(decl);
        const std::string from = params.string("from", "");
        const std::string to = params.string("to", "");
        atParam(params, "from", [&] { requireColorSpace(*ocioConfig(), from); });
        atParam(params, "to", [&] { requireColorSpace(*ocioConfig(), to); });
        return atParam(params, "from", [&] { return ColorTransform(from, to); });
    }

    std::string to_;
    ColorTransform transform_;
};

}  // namespace

NodeType colorSpaceNodeType() {
    NodeType type;
    type.name = "ColorSpace";
    type.doc = "Converts R, G, B (or a lone grey channel) between two OpenColorIO colour spaces; "
               "alpha and other channels pass unchanged. The config is $OCIO, else filmcomp's "
               "own (linear, sRGB, Rec.709, ACEScg, raw).";
    type.params = {
        {"in", ParamKind::Input, "", "the image to convert", true, {}},
        {"from", ParamKind::String, "", "colour space the input is in, e.g. linear", true, {}},
        {"to", ParamKind::String, "", "colour space to convert to, e.g. ACEScg", true, {}},
    };
    type.create = [](const NodeDecl& decl) { return std::make_unique<ColorSpaceNode>(decl); };
    return type;
}

}  // namespace filmcomp::nodes
