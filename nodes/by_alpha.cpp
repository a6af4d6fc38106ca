#include "nodes/by_alpha.h"

#include "nodes/channels.h"

namespace filmcomp::nodes {

ByAlphaNode::ByAlphaNode(const NodeParams& params, const std::string& purpose, Scale scale)
    : PerChannelNode(params, purpose), alpha_(params.string("alpha")), scale_(scale) {}

std::vector<ParamSpec> ByAlphaNode::params() {
    return {ParamSpec::input("in", "input image"),
            ChannelSelection::spec("rgb"),
            ParamSpec::string("alpha", "A", "the channel to multiply or divide by (never scaled itself)")};
}

int ByAlphaNode::alphaIndex(const ImageInfo& image) const {
    const int index = image.channelIndex(alpha_);
    if (index < 0) throw Error("the input has no alpha channel '" + alpha_ + "' " + purpose() + " by " + channelsItHas(image));
    return index;
}

ImageInfo ByAlphaNode::info(const std::vector<const ImageInfo*>& inputs) const {
    asNodeError(*this, [&] { alphaIndex(*inputs[0]); });
    return PerChannelNode::info(inputs);
}

namespace {
struct ScaledChannels : Plan {
    ColorChannels channels;
};
}  // namespace

PlanPtr ByAlphaNode::prepare(PrepareContext& ctx) const {
    auto plan = std::make_shared<ScaledChannels>();
    const ImageInfo& image = ctx.inputInfo(0);
    plan->channels.alpha = alphaIndex(image);
    for (const ChannelSelection::Channel& c : selection().of(image, purpose()))
        if (c.index != plan->channels.alpha) plan->channels.color.push_back(c.index);
    return plan;
}

void ByAlphaNode::compute(TileContext& ctx, const Plan& plan) const {
    ImageBuffer& out = ctx.output();
    out.copyFrom(ctx.inputTile(0));
    scale_(out, planAs<ScaledChannels>(plan).channels);
}

}  // namespace filmcomp::nodes
