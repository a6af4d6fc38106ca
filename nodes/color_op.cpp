#include "nodes/color_op.h"

namespace filmcomp::nodes {

ImageInfo ColorOpNode::info(const std::vector<const ImageInfo*>& inputs) const {
    ImageInfo info = *inputs[0];
    makeTransform(info);
    info.metadata[kColorSpaceKey] = resultColorSpace(info);
    info.metadata.erase(kDecodedFromKey);  // the pixels are no longer what Read decoded
    return info;
}

namespace {
struct TransformPlan : Plan {
    explicit TransformPlan(ColorTransform t) : transform(std::move(t)) {}
    ColorTransform transform;
};
}  // namespace

PlanPtr ColorOpNode::prepare(PrepareContext& ctx) const {
    return std::make_shared<TransformPlan>(makeTransform(ctx.inputInfo(0)));
}

void ColorOpNode::compute(TileContext& ctx, const Plan& plan) const {
    const ColorTransform& transform = planAs<TransformPlan>(plan).transform;
    const ColorChannels channels = ColorChannels::of(ctx.outputInfo());
    if (transform.isIdentity() || channels.color.empty()) {
        ctx.forwardInput(0);
        return;
    }
    ImageBuffer& out = ctx.output();
    out.copyFrom(ctx.inputTile(0));
    transform.apply(out, channels);
}

}  // namespace filmcomp::nodes
