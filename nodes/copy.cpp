#include "nodes/copy.h"

#include "nodes/channels.h"
#include "nodes/merge_ops.h"

#include <algorithm>

namespace filmcomp::nodes {

namespace {

// The channel names a list parameter holds, each given once.
std::vector<std::string> channelNames(const NodeParams& p, const std::string& name) {
    std::vector<std::string> names;
    for (const Value& v : p.value(name).asList()) {
        if (!v.isString()) p.fail(name, "expected channel names, e.g. [Z, A]");
        if (std::find(names.begin(), names.end(), v.asString()) != names.end())
            p.fail(name, "names channel '" + v.asString() + "' twice");
        names.push_back(v.asString());
    }
    if (names.empty()) p.fail(name, "needs at least one channel");
    return names;
}

class Copy final : public Node {
public:
    explicit Copy(const NodeParams& p)
        : Node(p.decl()), from_(channelNames(p, "channels")), channelsAt_(p.where("channels")),
          bbox_(bboxRule(p, "in", "from")) {
        to_ = p.has("to") ? channelNames(p, "to") : from_;
        if (to_.size() != from_.size())
            p.fail("to", "names " + std::to_string(to_.size()) + " channels for the " + std::to_string(from_.size()) +
                             " of `channels`");
    }
    std::vector<std::string> inputSlots() const override { return {"in", "from"}; }

    ImageInfo info(const std::vector<const ImageInfo*>& in) const override {
        ImageInfo out = *in[0];
        for (const std::string& c : from_)
            if (in[1]->channelIndex(c) < 0) throw Error(noChannel("`from`", c, *in[1]), channelsAt_, id());
        for (const std::string& c : to_)
            if (!out.hasChannel(c)) out.channels.push_back(c);
        out.dataWindow = resultWindow(bbox_, in[0]->dataWindow, in[1]->dataWindow);
        return out;
    }

    void compute(TileContext& ctx, const Plan& /*plan*/) const override {
        const ImageInfo& infoIn = ctx.inputInfo(0);
        const ImageInfo& infoFrom = ctx.inputInfo(1);
        // Per output channel, where it comes from: which input and which of its channels.
        struct Source {
            int input;
            int channel;
        };
        std::vector<Source> sources;
        for (const std::string& c : ctx.outputInfo().channels) {
            const auto copied = std::find(to_.begin(), to_.end(), c);
            if (copied != to_.end()) sources.push_back({1, infoFrom.channelIndex(from_[size_t(copied - to_.begin())])});
            else sources.push_back({0, infoIn.channelIndex(c)});
        }
        const ImageBuffer* inputs[2] = {&ctx.inputTile(0), &ctx.inputTile(1)};
        ImageBuffer& out = ctx.output();
        const size_t n = sources.size();
        for (size_t i = 0; i < out.pixelCount(); ++i)
            for (size_t c = 0; c < n; ++c) {
                const ImageBuffer& src = *inputs[sources[c].input];
                out.data()[i * n + c] = src.data()[i * size_t(src.channels()) + size_t(sources[c].channel)];
            }
    }

private:
    std::vector<std::string> from_, to_;
    SourceLocation channelsAt_;
    DataWindowRule bbox_;
};

}  // namespace

NodeType copyNodeType() {
    return {"Copy",
            "Copies channels of `from` by name into `in`, which passes through with its other channels, "
            "frame and metadata (Nuke's Copy: A is `from`, B is `in`). `to` renames the copies, in order; "
            "a channel `in` lacks is added after its own. Values are copied as they are, with no colour "
            "conversion. Outside an input's data window its channels are 0.",
            {ParamSpec::input("in", "B: the image that passes through"),
             ParamSpec::input("from", "A: the image the channels come from"),
             ParamSpec::list("channels", {}, "names of the channels of `from` to copy, e.g. [Z, A]").require(),
             ParamSpec::list("to", {}, "the names the copies get in the result, one per channel").note("the same names"),
             bboxSpec("in", "from")},
            [](const NodeParams& p) { return std::make_unique<Copy>(p); }};
}

}  // namespace filmcomp::nodes
