#include "nodes/channel_merge.h"

#include "nodes/channels.h"
#include "nodes/merge_ops.h"

#include <algorithm>
#include <stdexcept>

namespace filmcomp::nodes {

namespace {

// Nuke's ChannelMerge operations on two single values. Most are Merge's formulas with each
// channel serving as its own alpha (in: Ab, out: A(1-b), stencil: B(1-a), xor: A+B-2AB); two are
// ChannelMerge's own.
enum class OwnFormula { None, Union, BIfNotA };

struct ChannelOperation {
    const char* name;
    MergeOperation merge;  // used when `own` is None
    OwnFormula own;
};

constexpr ChannelOperation kOperations[] = {
    {"absminus", MergeOperation::Difference, OwnFormula::None},
    {"b if not a", MergeOperation::Copy, OwnFormula::BIfNotA},
    {"divide", MergeOperation::Divide, OwnFormula::None},
    {"from", MergeOperation::From, OwnFormula::None},
    {"in", MergeOperation::In, OwnFormula::None},
    {"max", MergeOperation::Max, OwnFormula::None},
    {"min", MergeOperation::Min, OwnFormula::None},
    {"minus", MergeOperation::Minus, OwnFormula::None},
    {"multiply", MergeOperation::Multiply, OwnFormula::None},
    {"out", MergeOperation::Out, OwnFormula::None},
    {"plus", MergeOperation::Plus, OwnFormula::None},
    {"stencil", MergeOperation::Stencil, OwnFormula::None},
    {"union", MergeOperation::Copy, OwnFormula::Union},
    {"xor", MergeOperation::Xor, OwnFormula::None},
};

std::vector<std::string> operationNames() {
    std::vector<std::string> names;
    for (const ChannelOperation& o : kOperations) names.push_back(o.name);
    return names;
}

const ChannelOperation& operationNamed(const std::string& name) {
    for (const ChannelOperation& o : kOperations)
        if (name == o.name) return o;
    throw std::logic_error("unknown ChannelMerge operation '" + name + "'");
}

float combine(const ChannelOperation& op, float A, float B) {
    switch (op.own) {
        case OwnFormula::Union: return float(double(A) + double(B) - double(A) * double(B));
        case OwnFormula::BIfNotA: return A != 0 ? A : B;
        case OwnFormula::None: break;
    }
    return mergeValue(op.merge, A, B, A, B);
}

// A channel parameter's name, and where it was written for the error when the image lacks it.
struct ChannelParam {
    std::string name;
    SourceLocation where;
};

class ChannelMerge final : public Node {
public:
    explicit ChannelMerge(const NodeParams& p)
        : Node(p.decl()), op_(operationNamed(p.string("operation"))), a_(param(p, "a_channel")),
          b_(param(p, "b_channel")), output_(p.string("output")) {
        if (output_.empty()) p.fail("output", "needs a channel name");
    }
    std::vector<std::string> inputSlots() const override { return {"in", "b"}; }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        require(*in[0], "A (in)", a_);
        require(*in[1], "B (b)", b_);
        ImageInfo out = *in[1];
        if (!out.hasChannel(output_)) out.channels.push_back(output_);
        out.dataWindow = unite(in[0]->dataWindow, in[1]->dataWindow);
        return out;
    }

    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        const ImageBuffer& a = ctx.inputTile(0);
        const ImageBuffer& b = ctx.inputTile(1);
        ImageBuffer& out = ctx.output();
        const size_t ca = size_t(ctx.inputInfo(0).channelIndex(a_.name));
        const size_t cb = size_t(ctx.inputInfo(1).channelIndex(b_.name));
        const size_t co = size_t(ctx.outputInfo().channelIndex(output_));
        const size_t na = size_t(a.channels()), nb = size_t(b.channels()), no = size_t(out.channels());
        for (size_t i = 0; i < out.pixelCount(); ++i) {
            const float* pb = b.data() + i * nb;
            float* po = out.data() + i * no;
            std::copy(pb, pb + nb, po);  // B's channels come first, in B's order
            po[co] = combine(op_, a.data()[i * na + ca], pb[cb]);
        }
    }

private:
    static ChannelParam param(const NodeParams& p, const std::string& name) {
        const std::string channel = p.string(name);
        if (channel.empty()) p.fail(name, "needs a channel name");
        return {channel, p.where(name)};
    }
    void require(const ImageInfo& image, const std::string& which, const ChannelParam& channel) const {
        if (image.channelIndex(channel.name) < 0) throw Error(noChannel(which, channel.name, image), channel.where, id());
    }

    const ChannelOperation& op_;
    ChannelParam a_, b_;
    std::string output_;
};

}  // namespace

NodeType channelMergeNodeType() {
    return {"ChannelMerge",
            "Combines one channel of A (in) with one of B (b) into channel `output` of B; B's other "
            "channels pass through (Nuke's ChannelMerge; by default the union of both alphas). "
            "Operations on the two values A, B: union A+B-AB, absminus |A-B|, b if not a (A where A "
            "is not 0, else B), divide A/B (0 if both are negative or B is 0), from B-A, in AB, max, "
            "min, minus A-B, multiply AB (A if both are negative), out A(1-B), plus A+B, stencil "
            "B(1-A), xor A+B-2AB. The data window is the union of both; values are used as they are, "
            "with no colour conversion.",
            {ParamSpec::input("in", "A: the image with the channel to merge in"),
             ParamSpec::input("b", "B: the image that passes through and receives the result"),
             ParamSpec::string("a_channel", "A", "the channel of A"),
             ParamSpec::string("b_channel", "A", "the channel of B"),
             ParamSpec::string("output", "A", "the channel of the result that receives the merge (added when B lacks it)"),
             ParamSpec::choice("operation", operationNames(), "union", "how the two values combine (above)")},
            [](const NodeParams& p) { return std::make_unique<ChannelMerge>(p); }};
}

}  // namespace filmcomp::nodes
