#include "nodes/shuffle.h"

#include "nodes/channels.h"

namespace filmcomp::nodes {

namespace {

// One output channel: copied from an input channel, or a constant.
struct ChannelSource {
    std::string name;
    std::string from;  // input channel name; empty = constant
    float constant = 0;
};

class Shuffle final : public Node {
public:
    explicit Shuffle(const NodeParams& p) : Node(p.decl()) {
        for (const auto& [name, source] : p.value("channels").asMap()) {
            ChannelSource s;
            s.name = name;
            if (source.isNumber()) s.constant = float(source.asFiniteNumber());
            else if (source.isString()) s.from = source.asString();
            else p.fail("channels", "'" + name + "' must name an input channel or be a number");
            sources_.push_back(s);
        }
        if (sources_.empty()) p.fail("channels", "needs at least one channel");
    }
    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        ImageInfo out = *in[0];
        out.channels.clear();
        for (const ChannelSource& s : sources_) {
            if (!s.from.empty() && in[0]->channelIndex(s.from) < 0)
                fail("channel '" + s.name + "': " + noChannel("the input", s.from, *in[0]));
            out.channels.push_back(s.name);
        }
        return out;
    }

    // Per output channel, the input channel it copies (-1: its constant).
    struct Indices : Plan {
        std::vector<int> of;
    };

    PlanPtr prepare(PrepareContext& ctx) const override {
        auto plan = std::make_shared<Indices>();
        for (const ChannelSource& s : sources_) plan->of.push_back(s.from.empty() ? -1 : ctx.inputInfo(0).channelIndex(s.from));
        return plan;
    }

    void compute(TileContext& ctx, const Plan& plan) const override {
        const std::vector<int>& index = planAs<Indices>(plan).of;
        const ImageBuffer& in = ctx.inputTile(0);
        ImageBuffer& out = ctx.output();
        const size_t nin = size_t(in.channels()), nout = sources_.size();
        for (size_t i = 0; i < out.pixelCount(); ++i)
            for (size_t c = 0; c < nout; ++c)
                out.data()[i * nout + c] = index[c] >= 0 ? in.data()[i * nin + size_t(index[c])] : sources_[c].constant;
    }

private:
    std::vector<ChannelSource> sources_;
};

}  // namespace

NodeType shuffleNodeType() {
    return {"Shuffle",
            "Renames, copies, reorders or fills channels: channels: {R: G, G: R, B: B, A: 1}.",
            {ParamSpec::input("in", "input image"),
             ParamSpec::map("channels", {}, "output channel -> input channel name or constant").require()},
            [](const NodeParams& p) { return std::make_unique<Shuffle>(p); }};
}

}  // namespace filmcomp::nodes
