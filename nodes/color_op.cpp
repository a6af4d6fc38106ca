#include "nodes/color_op.h"

namespace filmcomp::nodes {

ImageInfo ColorOpNode::info(const std::vector<const ImageInfo*>& inputs) const {
    ImageInfo info = *inputs[0];
    makeTransform(info);
    info.metadata[kColorSpaceKey] = resultColorSpace(info);
    info.metadata.erase(kDecodedFromKey);  // the pixels are no longer what Read decoded
    return info;
}

void ColorOpNode::prepare(PrepareContext& ctx) { transform_.emplace(makeTransform(ctx.inputInfo(0))); }

void ColorOpNode::compute(TileContext& ctx) const {
    if (!transform_) fail("tile requested before prepare()");
    const ColorChannels channels = ColorChannels::of(ctx.outputInfo());
    if (transform_->isIdentity() || channels.color.empty()) {
        ctx.forwardInput(0);
        return;
    }
    ImageBuffer& out = ctx.output();
    out.copyFrom(ctx.input(0, ctx.tile()));
    transform_->apply(out, channels);
}

}  // namespace filmcomp::nodes
